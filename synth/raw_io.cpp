#include "synth/raw_io.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/limits.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace btf {
namespace {

constexpr int kParts = 1 + kDirectionCount;
constexpr const char* kFormat = "raw-btf";
constexpr const char* kDirectionSet =
    "thesis-81: theta 0,17,34,51,68,85 deg with 1,6,12,18,20,24 phi steps, theta-major";

std::string partName(int part) {
    if (part == 0) return "mask";
    char name[16];
    std::snprintf(name, sizeof(name), "view%02d", part - 1);
    return name;
}

OIIO::ImageSpec partSpec(int part, int r, const RawBtfInfo& info) {
    const int side = kRawMosaicTiles * r;
    OIIO::ImageSpec spec(side, side, part == 0 ? 1 : 3, OIIO::TypeDesc::FLOAT);
    spec.channelnames =
        part == 0 ? std::vector<std::string>{"A"} : std::vector<std::string>{"R", "G", "B"};
    spec.alpha_channel = part == 0 ? 0 : -1;
    spec.attribute("oiio:subimagename", partName(part));
    // Uncompressed: the raw BTF is an intermediate, written and read back whole, and zlib
    // (zips) costs seconds per file and saves less than half of it.
    spec.attribute("compression", "none");
    spec.attribute("btf:format", kFormat);
    spec.attribute("btf:version", kRawBtfVersion);
    spec.attribute("btf:resolution", r);
    if (part == 0) {
        spec.attribute("btf:directions", kDirectionSet);
        spec.attribute("btf:scene", info.scene_json);
        spec.attribute("btf:seed", std::to_string(info.seed));
    }
    return spec;
}

// Offset of row y of tile (index % 9, index / 9) in a 9R x 9R mosaic of `channels` floats.
size_t tileRow(int index, int r, int channels, int y) {
    const int side = kRawMosaicTiles * r;
    const int x0 = (index % kRawMosaicTiles) * r, y0 = (index / kRawMosaicTiles) * r;
    return (size_t(y0 + y) * side + x0) * channels;
}

void toMosaic(int index, int r, int channels, const float* tile, float* mosaic) {
    const size_t row = size_t(r) * channels;
    for (int y = 0; y < r; ++y)
        std::copy(tile + y * row, tile + (y + 1) * row, mosaic + tileRow(index, r, channels, y));
}

void fromMosaic(int index, int r, int channels, const float* mosaic, float* tile) {
    const size_t row = size_t(r) * channels;
    for (int y = 0; y < r; ++y) {
        const float* m = mosaic + tileRow(index, r, channels, y);
        std::copy(m, m + row, tile + y * row);
    }
}

}  // namespace

void writeRawBtf(const std::filesystem::path& path, const RawBtf& raw, const RawBtfInfo& info) {
    const int r = raw.resolution;
    if (r < 1 ||
        raw.rgb.size() != size_t(kDirectionCount) * kDirectionCount * raw.pixelCount() * 3 ||
        raw.mask.size() != size_t(kDirectionCount) * raw.pixelCount())
        throw Error("cannot write " + path.string() +
                    ": the raw BTF's buffers do not match its resolution");
    AtomicFile file(path);
    auto out = OIIO::ImageOutput::create("exr");
    if (!out) throw Error("cannot write " + path.string() + ": " + OIIO::geterror());
    std::vector<OIIO::ImageSpec> specs;
    for (int p = 0; p < kParts; ++p) specs.push_back(partSpec(p, r, info));
    if (!out->supports("multiimage"))
        throw Error("cannot write " + path.string() +
                    ": this OpenImageIO cannot write multi-part EXR");
    const std::string temp = file.tempPath().string();
    if (!out->open(temp, kParts, specs.data()))
        throw Error("cannot write " + path.string() + ": " + out->geterror());

    const int side = kRawMosaicTiles * r;
    std::vector<float> mosaic(size_t(side) * side * 3);
    for (int p = 0; p < kParts; ++p) {
        if (p > 0 && !out->open(temp, specs[size_t(p)], OIIO::ImageOutput::AppendSubimage))
            throw Error("cannot write " + path.string() + ": " + out->geterror());
        if (p == 0) {
            for (int v = 0; v < kDirectionCount; ++v)
                toMosaic(v, r, 1, raw.viewMask(v), mosaic.data());
        } else {
            for (int l = 0; l < kDirectionCount; ++l)
                toMosaic(l, r, 3, raw.image(p - 1, l), mosaic.data());
        }
        if (!out->write_image(OIIO::TypeDesc::FLOAT, mosaic.data()))
            throw Error("cannot write " + path.string() + ": " + out->geterror());
    }
    if (!out->close()) throw Error("cannot write " + path.string() + ": " + out->geterror());
    file.commit();
}

namespace {

struct RawReader {
    std::string name;  // the file, for messages
    Error fail(const std::string& what) const { return Error("raw BTF " + name + ": " + what); }

    // Format, version and resolution of part 0; returns R.
    int readHeader(const OIIO::ImageSpec& first, RawBtfInfo* info) const {
        if (first.get_string_attribute("btf:format") != kFormat)
            throw fail("not a raw BTF (attribute btf:format is not \"raw-btf\")");
        const int version = first.get_int_attribute("btf:version", -1);
        if (version != kRawBtfVersion)
            throw fail("format version " + std::to_string(version) + ", this build reads version " +
                       std::to_string(kRawBtfVersion));
        const int r = first.get_int_attribute("btf:resolution", 0);
        if (!kResolution.admits(r) || !isPowerOfTwo(r))
            throw fail("btf:resolution " + std::to_string(r) + " is not a power of two in " +
                       rangeText(kResolution));
        if (info) {
            info->scene_json = first.get_string_attribute("btf:scene");
            info->seed =
                std::strtoull(first.get_string_attribute("btf:seed", "0").c_str(), nullptr, 10);
        }
        return r;
    }

    // Part p (0: the masks, 1 + v: view v's light images) into `raw`, through `mosaic`.
    void readPart(OIIO::ImageInput& in, int p, RawBtf& raw, std::vector<float>& mosaic) const {
        const int r = raw.resolution, side = kRawMosaicTiles * r;
        if (!in.seek_subimage(p, 0))
            throw fail("has " + std::to_string(p) + " parts, expected " + std::to_string(kParts));
        const OIIO::ImageSpec& spec = in.spec();
        const int channels = p == 0 ? 1 : 3;
        const std::string part = partName(p);
        if (spec.get_string_attribute("oiio:subimagename") != part)
            throw fail("part " + std::to_string(p) + " is named \"" +
                       std::string(spec.get_string_attribute("oiio:subimagename")) +
                       "\", expected \"" + part + "\"");
        if (spec.width != side || spec.height != side || spec.nchannels != channels)
            throw fail("part " + part + " is " + std::to_string(spec.width) + " x " +
                       std::to_string(spec.height) + " x " + std::to_string(spec.nchannels) +
                       ", expected " + std::to_string(side) + " x " + std::to_string(side) + " x " +
                       std::to_string(channels));
        if (!in.read_image(p, 0, 0, channels, OIIO::TypeDesc::FLOAT, mosaic.data()))
            throw fail("cannot read part " + part + ": " + in.geterror());
        const size_t count = size_t(side) * side * channels;
        for (size_t i = 0; i < count; ++i) {
            const float x = mosaic[i];
            if (!std::isfinite(x) || x < 0.0f || (p == 0 && x > 1.0f))
                throw fail("part " + part + " holds " + std::to_string(x) + " at value " +
                           std::to_string(i) +
                           (p == 0 ? " (coverage must be in [0, 1])"
                                   : " (radiance must be finite and >= 0)"));
        }
        for (int i = 0; i < kDirectionCount; ++i) {
            if (p == 0)
                fromMosaic(i, r, 1, mosaic.data(), raw.viewMask(i));
            else
                fromMosaic(i, r, 3, mosaic.data(), raw.image(p - 1, i));
        }
    }
};

}  // namespace

RawBtf readRawBtf(const std::filesystem::path& path, RawBtfInfo* info) {
    const RawReader reader{path.string()};
    if (!std::filesystem::exists(path)) throw reader.fail("file not found");
    auto in = OIIO::ImageInput::open(reader.name);
    if (!in) throw reader.fail("cannot open: " + OIIO::geterror());
    RawBtf raw(reader.readHeader(in->spec(), info));
    const int side = kRawMosaicTiles * raw.resolution;
    std::vector<float> mosaic(size_t(side) * side * 3);
    for (int p = 0; p < kParts; ++p) reader.readPart(*in, p, raw, mosaic);
    if (in->seek_subimage(kParts, 0))
        throw reader.fail("has more than " + std::to_string(kParts) + " parts");
    return raw;
}

}  // namespace btf
