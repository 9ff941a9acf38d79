#include "synth/estimate.h"

#include "core/directions.h"
#include "core/error.h"
#include "core/log.h"
#include "core/package.h"
#include "synth/compress.h"
#include "synth/memory_model.h"
#include "synth/raw_io.h"
#include "synth/trace.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

namespace btf {
namespace {

constexpr int kCalibrationResolution = 16;

// The package's parts uncompressed: the BTF maps from the layout (components as requested,
// the most the maps can hold), the rest from the scene.
uint64_t packageBytes(const Scene& scene) {
    const std::vector<int> sizes = pyramidLevelSizes(scene.btf.resolution);
    const int n = scene.btf.directions.count();
    const PackageLayout layout = packageLayout(sizes, scene.btf.components, n);
    const auto texels = [](int w, int h, int c) { return uint64_t(w) * uint64_t(h) * c * 4; };
    uint64_t bytes = texels(layout.eigen_size.x, layout.eigen_size.y, 4) +
                     texels(layout.weight_size.x, layout.weight_size.y, 4) + texels(n, n, 3) +
                     2 * texels(kIndexMapWidth, kIndexMapHeight, 3) + texels(2, n, 3) +
                     texels(scene.height.width, scene.height.height, 4);
    for (const Texture* t : {&scene.ambient, &scene.diffuse, &scene.specular})
        bytes += texels(t->image.width, t->image.height, t == &scene.ambient ? 3 : 4);
    return bytes;
}

struct Calibration {
    double rays = 0;  // primary + shadow + bounce, each ring's view weighted by the ring's size
    double trace_seconds = 0;  // likewise
    double setup_seconds = 0;  // mesh and BVH: they do not depend on R
    RawBtf raw;                // the ring views' images repeated over each ring
};

// One view per ring at R', each weighted by its ring's size (a ring's views differ by phi
// only, so they cost alike).
Calibration traceRings(Scene scene, int resolution) {
    scene.btf.resolution = resolution;
    Calibration c;
    TraceStats setup;
    const Tracer tracer(scene, &setup);
    c.setup_seconds = setup.setup_seconds;
    c.raw = RawBtf(resolution, scene.btf.directions);
    const DirectionSet& set = scene.btf.directions;
    for (int ring = 0; ring < set.ringCount(); ++ring) {
        const int first = set.ringStart(ring), count = set.rings()[size_t(ring)].phi_count;
        TraceStats traced;
        const RawBtf view = tracer.traceBtf({false, {first}, nullptr}, &traced);
        c.rays += double(traced.primary_rays + traced.shadow_rays + traced.bounce_rays) * count;
        c.trace_seconds += traced.trace_seconds * count;
        for (int v = first; v < first + count; ++v) {
            std::copy_n(view.image(first, 0), c.raw.pixelCount() * 3 * size_t(set.count()),
                        c.raw.image(v, 0));
            std::copy_n(view.viewMask(first), c.raw.pixelCount(), c.raw.viewMask(v));
        }
    }
    return c;
}

double stage2Seconds(const RawBtf& raw, const BtfSettings& settings) {
    Timer timer;
    compressBtf(raw, settings);
    return timer.seconds();
}

}  // namespace

nlohmann::json RunEstimate::toJson() const {
    return {
        {"calibration", {{"resolution", calibration_resolution}, {"seconds", calibration_seconds}}},
        {"rays", {{"primary", primary_rays}, {"total", rays}}},
        {"seconds",
         {{"setup", seconds_setup},
          {"trace", seconds_trace},
          {"stage2", seconds_stage2},
          {"total", seconds}}},
        {"peak_memory_bytes", peak_memory_bytes},
        {"package_bytes", package_bytes},
        {"raw_file_bytes", raw_file_bytes}};
}

RunEstimate estimateRun(const Scene& scene, bool file_io) {
    Timer timer;
    const LogSilence silence;  // the calibration's own progress is no news
    RunEstimate e;
    const int r = scene.btf.resolution;
    e.calibration_resolution = std::min(r, kCalibrationResolution);
    const Calibration c = traceRings(scene, e.calibration_resolution);
    const double pixels = double(r) * r;
    const double pixels_c = double(e.calibration_resolution) * e.calibration_resolution;
    // Each cost is a per-image overhead plus a per-pixel part, and the overhead dominates at
    // small R: times and rays are measured at R' and R' / 2 and fitted as a + b R^2.
    e.rays = uint64_t(std::llround(c.rays));
    e.seconds_setup = c.setup_seconds;
    e.seconds_trace = c.trace_seconds;
    e.seconds_stage2 = stage2Seconds(c.raw, scene.btf);
    if (r > e.calibration_resolution) {
        const Calibration low = traceRings(scene, e.calibration_resolution / 2);
        const double stage2_low = stage2Seconds(low.raw, scene.btf);
        const auto extrapolate = [&](double at_low, double at_high) {
            const double slope = std::max(0.0, (at_high - at_low) / (pixels_c - pixels_c / 4));
            return at_high + slope * (pixels - pixels_c);
        };
        e.rays = uint64_t(std::llround(extrapolate(low.rays, c.rays)));
        e.seconds_trace = extrapolate(low.trace_seconds, c.trace_seconds);
        e.seconds_stage2 = extrapolate(stage2_low, e.seconds_stage2);
    }
    // A calibration view is one tracer task (about 256 pixels), so it ran on one thread; the
    // run spreads its views over them all.
    e.seconds_trace /= double(std::min<size_t>(
        size_t(tbb::this_task_arena::max_concurrency()),
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
    e.seconds = e.seconds_setup + e.seconds_trace + e.seconds_stage2;
    const uint64_t n = uint64_t(scene.btf.directions.count());
    e.primary_rays = n * uint64_t(r) * uint64_t(r) * uint64_t(scene.btf.spp);
    e.peak_memory_bytes = estimatePeakMemory(scene, false, file_io);
    e.package_bytes = packageBytes(scene);
    const uint64_t side = uint64_t(rawMosaicTiles(int(n))) * uint64_t(r);
    e.raw_file_bytes = side * side * (1 + 3 * n) * 4;
    e.calibration_seconds = timer.seconds();
    return e;
}

uint64_t parseBytes(const std::string& text, const char* flag) {
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    double scale = 1;
    const std::string unit = end ? std::string(end) : "";
    if (unit == "K" || unit == "k")
        scale = 1024.0;
    else if (unit == "M" || unit == "m")
        scale = 1024.0 * 1024;
    else if (unit == "G" || unit == "g")
        scale = 1024.0 * 1024 * 1024;
    else if (unit == "T" || unit == "t")
        scale = 1024.0 * 1024 * 1024 * 1024;
    else if (!unit.empty())
        scale = -1;
    if (text.empty() || end == text.c_str() || scale < 0 || !std::isfinite(value) || value <= 0)
        throw Error(std::string(flag) +
                    ": expected a size in bytes such as 4G, 512M or 1000000, got '" + text + "'");
    return uint64_t(value * scale);
}

uint64_t availableMemoryBytes() {
    uint64_t available = 0;
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    uint64_t kib = 0;
    std::string unit;
    while (meminfo >> key >> kib >> unit)
        if (key == "MemAvailable:") available = kib * 1024;
    std::ifstream cgroup("/sys/fs/cgroup/memory.max");
    std::string limit;
    if (cgroup >> limit && limit != "max") {
        const uint64_t bytes = std::strtoull(limit.c_str(), nullptr, 10);
        if (bytes > 0 && (available == 0 || bytes < available)) available = bytes;
    }
    return available;
}

void requireMemory(uint64_t needed, uint64_t limit, const std::string& where) {
    if (limit == 0 || needed <= limit) return;
    const auto mib = [](uint64_t b) { return std::to_string((b + (1u << 20) - 1) >> 20); };
    throw Error("the run needs about " + mib(needed) +
                " MiB (estimate: synth/memory_model.h) but " + where + " allows " + mib(limit) +
                " MiB");
}

}  // namespace btf
