// The raw BTF on disk (btf-synth --raw-out, read back by --from-raw): one multi-part
// OpenEXR file, 32-bit float, lossless.
//
// Layout (R = resolution, every part 9R x 9R pixels, one common display window):
//   part 0 "mask"       1 channel "A": the coverage mask of all 81 views, a 9 x 9 mosaic:
//                       view w's R x R mask fills tile (column w % 9, row w / 9), i.e.
//                       pixels x in [(w % 9) R, (w % 9 + 1) R), y in [(w / 9) R, ...).
//   parts 1..81 "view00".."view80"
//                       3 channels "R", "G", "B": the 81 light images of one view in the
//                       same 9 x 9 mosaic (light l at tile (l % 9, l / 9)).
// Inside a tile, row 0 is the image's top row (the v = 1 side), as in RawBtf and every
// image file; values are linear RGB radiance (mean over the covered samples, not
// premultiplied) and coverage fractions in [0, 1]. Views and lights are indexed in the
// thesis's direction order (core/directions.h).
// Attributes on every part: oiio:subimagename (the part name), btf:format = "raw-btf",
// btf:version = 1, btf:resolution = R. On part 0 also btf:directions (the direction set),
// btf:scene (the effective scene JSON, may be empty) and btf:seed.
// `oiiotool --info -v RAW.exr` lists all of it.
#pragma once

#include "synth/raw_btf.h"

#include <cstdint>
#include <filesystem>
#include <string>

namespace btf {

inline constexpr int kRawBtfVersion = 1;
inline constexpr int kRawMosaicTiles = 9;  // 9 x 9 = 81 tiles per part

struct RawBtfInfo {
    std::string scene_json;  // the effective scene (Scene::json dumped), or empty
    uint64_t seed = 0;
};

// Writes atomically (temporary name beside the target, renamed when complete; an interrupt
// removes the temporary, core/atomic_file.h). Throws Error naming the file on failure.
void writeRawBtf(const std::filesystem::path& path, const RawBtf& raw, const RawBtfInfo& info = {});

// Reads and validates a file written by writeRawBtf: part count and names, sizes, channels,
// the format/version/resolution attributes, finite values and coverage in [0, 1]. Throws
// Error with one line naming the file and what is wrong.
RawBtf readRawBtf(const std::filesystem::path& path, RawBtfInfo* info = nullptr);

}  // namespace btf
