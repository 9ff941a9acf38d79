// Writes the small seeds of the raw and raw_part targets (tests/fuzz/corpus/raw*/) with the
// project's own writer: R 8 (the smallest resolution) over a 4-direction set, so a part is
// a 16 x 16 mosaic and an input a few kilobytes: the 81-direction seeds hold 82 parts of
// 72 x 72 and spend most of each input filling them.
#include "synth/raw_io.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace {

using namespace btf;

RawBtf small() {
    RawBtf raw(8, DirectionSet::fromAttribute("fuzz-4: theta 0,45 deg with 1,3 phi steps, "
                                              "theta-major, phi ascending from 0"));
    for (size_t i = 0; i < raw.rgb.size(); ++i) raw.rgb[i] = float(i % 7) * 0.125f;
    for (size_t i = 0; i < raw.mask.size(); ++i) raw.mask[i] = i % 5 == 0 ? 0.5f : 1.0f;
    return raw;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: make_raw_seed RAW_FOLDER RAW_PART_FOLDER\n");
        return 2;
    }
    const RawBtf raw = small();
    RawBtfInfo info;
    info.scene_json = "{}";
    info.seed = 7;
    std::filesystem::create_directories(argv[1]);
    const std::filesystem::path whole = std::filesystem::path(argv[1]) / "raw_r8_4dirs.exr";
    writeRawBtf(whole, raw, info);
    RawPartInfo part;
    part.scene = info;
    part.scene_hash = "0123456789abcdef";
    part.slice = 1;
    part.slices = 2;
    part.views = {1, 3};
    part.resolution = raw.resolution;
    std::filesystem::create_directories(argv[2]);
    const std::filesystem::path slice = std::filesystem::path(argv[2]) / "part_1_of_2_4dirs.exr";
    writeRawPart(slice, raw, part);
    // A seed the readers refuse would fuzz only their refusals.
    const RawBtf again = readRawBtf(whole);
    RawBtf views;
    readRawPart(slice, views);
    for (int v : part.views)
        for (int l = 0; l < raw.count(); ++l)
            if (!std::equal(raw.image(v, l), raw.image(v, l) + raw.pixelCount() * 3,
                            views.image(v, l)))
                return std::fprintf(stderr, "make_raw_seed: the slice reads back otherwise\n"), 1;
    if (again.rgb != raw.rgb || again.mask != raw.mask)
        return std::fprintf(stderr, "make_raw_seed: the raw BTF reads back otherwise\n"), 1;
    return 0;
}
