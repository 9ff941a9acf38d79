// Peak resident memory of `btf-synth SCENE -o NAME.btf.exr` as a function of the scene's
// btf.resolution R, btf.spp and the height map's W x H samples, before any work: for
// --dry-run, --max-memory and a batch job's memory request. README, "Peak memory", gives
// the formula and checks it against the measured peak (VmHWM) at R = 32, 64 and 128.
//
// Terms (bytes):
//   libraries   what the process holds whatever the scene: the shared libraries' pages, the
//               runtimes' arenas and the stages' small buffers, a constant fitted on stones;
//               plus the file I/O module with OpenImageIO's libraries (synth/file_io.h)
//               where the run loads them: a scene naming a file, --raw-out, --from-raw;
//   scene       the height map and the non-constant Ta / Td / Ts textures as floats;
//   raw_btf     n^2 R^2 RGB floats + n R^2 coverage floats, n the scene's direction count
//               (btf.directions: 81 by default, 151 for ubo2014-151);
//   trace       the tracer's mesh, Embree BVH and shading normals: 160 bytes per height
//               sample (fitted), plus with shadows on a non-tiled field the horizon table's
//               ceil(n / 4) bytes (2 bits per light: 21 for 81 lights) and its walk bounds,
//               a float per 16 samples and azimuth (at most n);
//   stage2      what stage 2 holds beside the raw BTF at its peak, and the package's relief
//               map while it is built beside the PCA, 64 bytes per height sample
//               (synth/compress.h, "Memory"): the level-0
//               matrices are built in the raw BTF's memory, so one channel's coarser levels,
//               (s_1^2 + .. + s_{L-1}^2) x n^2 floats; with the error pass (--stats), which
//               keeps the raw BTF whole, one channel's level-0 and level-1 matrices,
//               (R^2 + s_1^2) x n^2 floats;
//   write       at the end, with the raw BTF given back: the package, its encoded parts
//               and the writer's buffers (a fitted constant) and the relief map; with the
//               error pass the raw BTF is still whole then, and adds to it;
//   peak        libraries + scene + max(raw_btf + max(trace, stage2), write), or with the
//               error pass libraries + scene + raw_btf + max(trace, stage2, write).
#pragma once

#include "core/scene.h"

#include <nlohmann/json.hpp>

#include <cstdint>

namespace btf {

struct MemoryEstimate {
    uint64_t libraries = 0;
    uint64_t scene = 0;
    uint64_t raw_btf = 0;
    uint64_t trace = 0;
    uint64_t stage2 = 0;
    uint64_t write = 0;
    uint64_t peak = 0;

    operator uint64_t() const { return peak; }  // the bytes a caller budgets for
    nlohmann::json toJson() const;
};

// The estimate for the package run (-o) without --from-raw or --image; error_pass: with
// --stats's reconstruction errors; file_io: the run loads the file I/O module at its start
// (--raw-out, --from-raw, merge, --from-images: synth/file_io.h), as a scene naming a texture
// or environment file does too.
MemoryEstimate estimatePeakMemory(const Scene& scene, bool error_pass = false,
                                  bool file_io = false);

}  // namespace btf
