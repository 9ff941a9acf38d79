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
//
// A partial raw BTF (btf-synth --views I/N --raw-out PART.exr, combined by btf-synth merge)
// has the same layout with only the slice's view parts, in ascending view order after the
// mask (whose other tiles are 0), and three more attributes on part 0: btf:scene_hash (the
// scene's content hash, synth/content_hash.h), btf:slice ("I/N") and btf:views (the view
// indices, "0,4,8,..."). readRawBtf refuses it, naming the merge.
#pragma once

#include "synth/raw_btf.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace btf {

inline constexpr int kRawBtfVersion = 1;
inline constexpr int kRawMosaicTiles = 9;  // 9 x 9 = 81 tiles per part, the default set
// Tiles per side of a part's mosaic for n directions: ceil(sqrt(n)) (9 for 81, 13 for 151);
// tile i at (i % tiles, i / tiles), the tiles past n zero.
inline int rawMosaicTiles(int direction_count) {
    int tiles = 1;
    while (tiles * tiles < direction_count) ++tiles;
    return tiles;
}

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

struct RawPartInfo {
    RawBtfInfo scene;        // as for a whole raw BTF
    std::string scene_hash;  // contentHash of the scene it was traced from
    int slice = 0;           // I of I/N, 0-based
    int slices = 1;          // N
    std::vector<int> views;  // ascending view indices held
    int resolution = 0;      // R
};

// Writes the views `info.views` of `raw` (and their masks) as a partial raw BTF, atomically.
void writeRawPart(const std::filesystem::path& path, const RawBtf& raw, const RawPartInfo& info);

// The header of a partial raw BTF (no pixels read): format, version, resolution and the slice
// attributes checked. Throws Error naming the file.
RawPartInfo readRawPartHeader(const std::filesystem::path& path);

// Reads a partial raw BTF's views into `raw` (of its resolution, or allocated when
// raw.resolution is 0, the other views then 0 with coverage 0), with the same checks as
// readRawBtf plus the slice attributes. Only the slice's views and masks are written.
// Throws Error naming the file.
void readRawPart(const std::filesystem::path& path, RawBtf& raw, RawPartInfo* info = nullptr);

}  // namespace btf
