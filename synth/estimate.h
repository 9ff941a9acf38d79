// btf-synth --dry-run: what a run will cost before it starts, from the scene and a short
// calibration on this machine: rays, seconds, peak memory (synth/memory_model.h) and output
// bytes. --max-memory and a batch's memory check refuse a run from the same figures.
#pragma once

#include "core/scene.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace btf {

struct RunEstimate {
    int calibration_resolution = 0;  // R' of the calibration
    double calibration_seconds = 0;  // what the calibration itself took
    uint64_t primary_rays = 0;       // exact: 81 views x R^2 x spp
    uint64_t rays = 0;               // primary + shadow + bounce, scaled from the calibration
    double seconds_setup = 0;        // mesh and BVH, measured
    double seconds_trace = 0;        // scaled from the calibration views by pixels
    double seconds_stage2 = 0;       // stage 2 at R', scaled by pixels
    double seconds = 0;              // setup + trace + stage2
    uint64_t peak_memory_bytes = 0;  // estimatePeakMemory
    uint64_t package_bytes = 0;      // the package's parts uncompressed (the file is zip: less)
    uint64_t raw_file_bytes = 0;     // a whole raw BTF file (--raw-out)
    nlohmann::json toJson() const;
};

// Traces one view per theta ring at R' = min(R, 16) and at R' / 2, weighted by the ring's
// size, and times stage 2 on raw BTFs built from them (each ring's view repeated: the cost,
// not the values, is measured); times and rays are extrapolated linearly in R^2. Seconds at
// any R. file_io: the run loads btf-synth's file I/O module (estimatePeakMemory).
RunEstimate estimateRun(const Scene& scene, bool file_io = false);

// Bytes from "123", "512M", "4G", "1.5G" (K, M, G, T: powers of 1024). Throws Error
// "FLAG: ..." on anything else.
uint64_t parseBytes(const std::string& text, const char* flag);

// What this process may use: the smaller of MemAvailable (/proc/meminfo) and the cgroup's
// memory.max; 0 when neither is known.
uint64_t availableMemoryBytes();

// Throws Error "the run needs about N MiB (estimate: synth/memory_model.h) but only M MiB
// are available (WHERE)" when the estimate exceeds `limit` (0: no limit).
void requireMemory(uint64_t needed, uint64_t limit, const std::string& where);

}  // namespace btf
