// btf-synth stage 2 as a library call: filter + compress (synth/compress.h) + pack
// (synth/pack.h) + write the package (core/package.h), from a raw BTF in memory or, for
// --from-raw, from a raw BTF file (synth/raw_io.h).
#pragma once

#include "core/scene.h"
#include "synth/raw_btf.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace btf {

struct Stage2Options {
    // Measure the reconstruction errors (per level/channel, per Y/Cb/Cr image, RGB): one
    // more pass over the raw BTF, about a tenth of the stage's time. The per-level errors
    // of the PCA are always measured.
    bool measure_errors = true;
    // Written to the header as btf:content_hash when not empty (what a batch resumes by,
    // synth/content_hash.h).
    std::string content_hash;
};

// Compresses `raw` with scene.btf's settings (components, border, mean; the resolution is
// the raw BTF's), packs it with the scene's textures and writes `package` atomically.
// Returns the stage's stats (seconds per step, reconstruction errors, texture sizes, peak
// memory) as a JSON object for btf-synth's --stats. Throws Error on bad input or a failed
// write; no partial file is left.
nlohmann::json runStage2(const RawBtf& raw, const Scene& scene,
                         const std::filesystem::path& package, const Stage2Options& options = {});

// The same where the caller needs `raw` no more: without the error pass (measure_errors
// false) the stage takes its RGB over (compressConsumingRaw; raw.rgb is left empty), which
// lowers the peak by one channel's level-0 matrix and more, with the same package bit for bit.
// With measure_errors, raw is read as above and left whole.
nlohmann::json runStage2Consuming(RawBtf& raw, const Scene& scene,
                                  const std::filesystem::path& package,
                                  const Stage2Options& options = {});

// --from-raw: reads RAW (readRawBtf), checks that its resolution is the scene's
// btf.resolution (Error naming both otherwise), then runStage2. The stats gain
// seconds.read_raw.
nlohmann::json runStage2FromRaw(const std::filesystem::path& raw_file, const Scene& scene,
                                const std::filesystem::path& package,
                                const Stage2Options& options = {});

}  // namespace btf
