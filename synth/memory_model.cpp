#include "synth/memory_model.h"

#include "core/directions.h"
#include "core/package.h"

#include <algorithm>

namespace btf {
namespace {

constexpr uint64_t kMiB = uint64_t(1) << 20;

// Resident whatever the scene (code and data of the shared libraries btf-synth links, the
// C++, TBB and Embree runtimes, allocator arenas): fitted to the peak on stones at R = 64
// (README, "Peak memory"), where the trace is the peak and the other terms are computed.
constexpr uint64_t kLibraries = 30 * kMiB;
// At the end, once the raw BTF is given back: the package with its encoded parts, the
// writer's buffers and what the allocator keeps of stage 2's; fitted on stones at R = 32 and
// 64 (81-88 MiB resident then), where it barely moves with R. Below the other phases there.
constexpr uint64_t kWriteBytes = 50 * kMiB;
// The file I/O module and OpenImageIO's libraries (synth/file_io.h), in every phase of a run
// that loads them at its start: stones with --raw-out peaked 116 MiB above the package run,
// with a 512^2 PNG diffuse map 118 MiB (about 87 MiB of it file-backed pages).
constexpr uint64_t kFileIoBytes = 118 * kMiB;
// Per height sample while tracing: vertex copies (ours and Embree's), the triangles'
// indices, Embree's BVH and the relief surface's normals: fitted as kLibraries (R = 8, where
// the trace is the peak).
constexpr uint64_t kTraceBytesPerSample = 160;
// While tracing with shadows on a non-tiled field, the horizon table (synth/horizon.h): 2
// bits per height sample and light of the set, and a float per 4 x 4 block of samples and
// light azimuth, at most one azimuth per light (81 lights: 52 azimuths). Its build's scratch
// is freed before the raw BTF exists.
uint64_t horizonTableBytes(uint64_t samples, uint64_t lights) {
    return samples * ((lights + 3) / 4) + (samples + 15) / 16 * lights * sizeof(float);
}
// Per height sample in stage 2: the package's relief map (4 floats), built beside the PCA
// with its build's scratch (measured), and kept to the end.
constexpr uint64_t kReliefBytesPerSample = 16;
constexpr uint64_t kReliefBuildBytesPerSample = 64;

uint64_t textureBytes(const Texture& t) {
    return t.isConstant() ? 0 : uint64_t(t.image.data.size()) * sizeof(float);
}

// Whether any slot of the effective scene names a file ({"file": PATH}: a texture or an
// environment map), which the scene's loading reads through the file I/O module.
bool namesAFile(const nlohmann::json& json) {
    if (json.is_object() && json.contains("file")) return true;
    if (!json.is_structured()) return false;
    for (const auto& item : json)  // an object's values, an array's items
        if (namesAFile(item)) return true;
    return false;
}

}  // namespace

MemoryEstimate estimatePeakMemory(const Scene& scene, bool error_pass, bool file_io) {
    MemoryEstimate m;
    const uint64_t r = uint64_t(scene.btf.resolution), pixels = r * r;
    const uint64_t samples = uint64_t(scene.height.width) * uint64_t(scene.height.height);
    const uint64_t directions = uint64_t(scene.btf.directions.count());
    const uint64_t images = directions * directions;
    m.libraries = kLibraries + (file_io || namesAFile(scene.json) ? kFileIoBytes : 0);
    m.scene = uint64_t(scene.height.data.size()) * sizeof(float) + textureBytes(scene.ambient) +
              textureBytes(scene.diffuse) + textureBytes(scene.specular);
    m.raw_btf = (images * pixels * 3 + directions * pixels) * sizeof(float);
    m.trace = samples * kTraceBytesPerSample;
    if (scene.shadows && !scene.tiled) m.trace += horizonTableBytes(samples, directions);
    // Stage 2 at its peak (synth/compress.h, "Memory") beside the package's relief map: one
    // channel's coarser levels, or with the error pass its level-0 and level-1 matrices.
    const std::vector<int> sizes = pyramidLevelSizes(scene.btf.resolution);
    uint64_t rows = 0;
    for (size_t k = 1; k < sizes.size(); ++k) rows += uint64_t(sizes[k]) * uint64_t(sizes[k]);
    if (error_pass)
        rows = pixels + (sizes.size() > 1 ? uint64_t(sizes[1]) * uint64_t(sizes[1]) : 0);
    m.stage2 = rows * images * sizeof(float) + samples * kReliefBuildBytesPerSample;
    m.write = kWriteBytes + samples * kReliefBytesPerSample;
    // The error pass keeps the raw BTF whole until the package is written.
    const uint64_t end = error_pass ? m.raw_btf + m.write : m.write;
    m.peak = m.libraries + m.scene + std::max(m.raw_btf + std::max(m.trace, m.stage2), end);
    return m;
}

nlohmann::json MemoryEstimate::toJson() const {
    return {{"libraries", libraries}, {"scene", scene}, {"raw_btf", raw_btf}, {"trace", trace},
            {"stage2", stage2},       {"write", write}, {"peak", peak}};
}

}  // namespace btf
