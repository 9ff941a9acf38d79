#include "synth/raw_io.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/limits.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace btf {
namespace {

constexpr const char* kFormat = "raw-btf";
constexpr const char* kDirectionSet =
    "thesis-81: theta 0,17,34,51,68,85 deg with 1,6,12,18,20,24 phi steps, theta-major";

// File part p: 0 the mask, else 1 + views[p - 1].
std::string partName(int part, const std::vector<int>& views) {
    if (part == 0) return "mask";
    char name[16];
    std::snprintf(name, sizeof(name), "view%02d", views[size_t(part - 1)]);
    return name;
}

std::vector<int> allViews() {
    std::vector<int> views(kDirectionCount);
    for (int v = 0; v < kDirectionCount; ++v) views[size_t(v)] = v;
    return views;
}

std::string joinViews(const std::vector<int>& views) {
    std::string text;
    for (size_t i = 0; i < views.size(); ++i) text += (i ? "," : "") + std::to_string(views[i]);
    return text;
}

OIIO::ImageSpec partSpec(int part, int r, const std::vector<int>& views, const RawBtfInfo& info,
                         const RawPartInfo* slice) {
    const int side = kRawMosaicTiles * r;
    OIIO::ImageSpec spec(side, side, part == 0 ? 1 : 3, OIIO::TypeDesc::FLOAT);
    spec.channelnames =
        part == 0 ? std::vector<std::string>{"A"} : std::vector<std::string>{"R", "G", "B"};
    spec.alpha_channel = part == 0 ? 0 : -1;
    spec.attribute("oiio:subimagename", partName(part, views));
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
    if (part == 0 && slice) {
        spec.attribute("btf:scene_hash", slice->scene_hash);
        spec.attribute("btf:slice",
                       std::to_string(slice->slice) + "/" + std::to_string(slice->slices));
        spec.attribute("btf:views", joinViews(views));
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

void writeRawFile(const std::filesystem::path& path, const RawBtf& raw, const RawBtfInfo& info,
                  const std::vector<int>& views, const RawPartInfo* slice) {
    const int r = raw.resolution;
    if (r < 1 ||
        raw.rgb.size() != size_t(kDirectionCount) * kDirectionCount * raw.pixelCount() * 3 ||
        raw.mask.size() != size_t(kDirectionCount) * raw.pixelCount())
        throw Error("cannot write " + path.string() +
                    ": the raw BTF's buffers do not match its resolution");
    AtomicFile file(path);
    auto out = OIIO::ImageOutput::create("exr");
    if (!out) throw Error("cannot write " + path.string() + ": " + OIIO::geterror());
    const int parts = 1 + int(views.size());
    std::vector<OIIO::ImageSpec> specs;
    for (int p = 0; p < parts; ++p) specs.push_back(partSpec(p, r, views, info, slice));
    if (!out->supports("multiimage"))
        throw Error("cannot write " + path.string() +
                    ": this OpenImageIO cannot write multi-part EXR");
    const std::string temp = file.tempPath().string();
    if (!out->open(temp, parts, specs.data()))
        throw Error("cannot write " + path.string() + ": " + out->geterror());

    const int side = kRawMosaicTiles * r;
    std::vector<float> mosaic(size_t(side) * side * 3);
    for (int p = 0; p < parts; ++p) {
        if (p > 0 && !out->open(temp, specs[size_t(p)], OIIO::ImageOutput::AppendSubimage))
            throw Error("cannot write " + path.string() + ": " + out->geterror());
        if (p == 0) {
            std::fill(mosaic.begin(), mosaic.end(), 0.0f);
            for (int v : views) toMosaic(v, r, 1, raw.viewMask(v), mosaic.data());
        } else {
            for (int l = 0; l < kDirectionCount; ++l)
                toMosaic(l, r, 3, raw.image(views[size_t(p - 1)], l), mosaic.data());
        }
        if (!out->write_image(OIIO::TypeDesc::FLOAT, mosaic.data()))
            throw Error("cannot write " + path.string() + ": " + out->geterror());
    }
    if (!out->close()) throw Error("cannot write " + path.string() + ": " + out->geterror());
    file.commit();
}

}  // namespace

void writeRawBtf(const std::filesystem::path& path, const RawBtf& raw, const RawBtfInfo& info) {
    writeRawFile(path, raw, info, allViews(), nullptr);
}

void writeRawPart(const std::filesystem::path& path, const RawBtf& raw, const RawPartInfo& info) {
    if (info.views.empty() || !std::is_sorted(info.views.begin(), info.views.end()) ||
        info.views.front() < 0 || info.views.back() >= kDirectionCount)
        throw Error("cannot write " + path.string() +
                    ": the slice's views are not ascending in 0.." +
                    std::to_string(kDirectionCount - 1));
    writeRawFile(path, raw, info.scene, info.views, &info);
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

    // The slice attributes of a partial raw BTF: "I/N" with 0 <= I < N and the views of it.
    void readSlice(const OIIO::ImageSpec& first, RawPartInfo& info) const {
        if (!first.find_attribute("btf:views"))
            throw fail("is a whole raw BTF, not a slice (no btf:views): use --from-raw");
        info.scene_hash = first.get_string_attribute("btf:scene_hash");
        const std::string slice = first.get_string_attribute("btf:slice");
        if (std::sscanf(slice.c_str(), "%d/%d", &info.slice, &info.slices) != 2 ||
            info.slices < 1 || info.slice < 0 || info.slice >= info.slices)
            throw fail("btf:slice is \"" + slice + "\", expected I/N with 0 <= I < N");
        info.views.clear();
        const std::string views = first.get_string_attribute("btf:views");
        for (size_t at = 0; at < views.size();) {
            const size_t comma = std::min(views.find(',', at), views.size());
            char* end = nullptr;
            const long v = std::strtol(views.c_str() + at, &end, 10);
            if (end != views.c_str() + comma || v < 0 || v >= kDirectionCount ||
                (!info.views.empty() && v <= info.views.back()))
                throw fail("btf:views is \"" + views + "\", expected ascending view indices");
            info.views.push_back(int(v));
            at = comma + 1;
        }
        if (info.views.empty()) throw fail("btf:views lists no view");
    }

    // File part p (0: the masks of `views`, else view views[p - 1]'s light images) into `raw`.
    void readPart(OIIO::ImageInput& in, int p, const std::vector<int>& views, RawBtf& raw,
                  std::vector<float>& mosaic) const {
        const int r = raw.resolution, side = kRawMosaicTiles * r;
        const int parts = 1 + int(views.size());
        if (!in.seek_subimage(p, 0))
            throw fail("has " + std::to_string(p) + " parts, expected " + std::to_string(parts));
        const OIIO::ImageSpec& spec = in.spec();
        const int channels = p == 0 ? 1 : 3;
        const std::string part = partName(p, views);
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
        checkValues(part, p == 0, mosaic.data(), size_t(side) * side * channels);
        if (p == 0) {
            for (int v : views) fromMosaic(v, r, 1, mosaic.data(), raw.viewMask(v));
        } else {
            for (int l = 0; l < kDirectionCount; ++l)
                fromMosaic(l, r, 3, mosaic.data(), raw.image(views[size_t(p - 1)], l));
        }
    }

    void checkValues(const std::string& part, bool coverage, const float* values,
                     size_t count) const {
        for (size_t i = 0; i < count; ++i) {
            const float x = values[i];
            if (!std::isfinite(x) || x < 0.0f || (coverage && x > 1.0f))
                throw fail("part " + part + " holds " + std::to_string(x) + " at value " +
                           std::to_string(i) +
                           (coverage ? " (coverage must be in [0, 1])"
                                     : " (radiance must be finite and >= 0)"));
        }
    }

    // Every part of a file holding `views`, and nothing after them.
    void readParts(OIIO::ImageInput& in, const std::vector<int>& views, RawBtf& raw) const {
        const int side = kRawMosaicTiles * raw.resolution;
        std::vector<float> mosaic(size_t(side) * side * 3);
        const int parts = 1 + int(views.size());
        for (int p = 0; p < parts; ++p) readPart(in, p, views, raw, mosaic);
        if (in.seek_subimage(parts, 0))
            throw fail("has more than " + std::to_string(parts) + " parts");
    }

    std::unique_ptr<OIIO::ImageInput> open() const {
        if (!std::filesystem::exists(name)) throw fail("file not found");
        auto in = OIIO::ImageInput::open(name);
        if (!in) throw fail("cannot open: " + OIIO::geterror());
        return in;
    }
};

}  // namespace

RawBtf readRawBtf(const std::filesystem::path& path, RawBtfInfo* info) {
    const RawReader reader{path.string()};
    auto in = reader.open();
    RawBtf raw(reader.readHeader(in->spec(), info));
    if (in->spec().find_attribute("btf:views"))
        throw reader.fail("is slice " + std::string(in->spec().get_string_attribute("btf:slice")) +
                          " of a raw BTF: combine the slices with btf-synth merge");
    reader.readParts(*in, allViews(), raw);
    return raw;
}

RawPartInfo readRawPartHeader(const std::filesystem::path& path) {
    const RawReader reader{path.string()};
    auto in = reader.open();
    RawPartInfo part;
    part.resolution = reader.readHeader(in->spec(), &part.scene);
    reader.readSlice(in->spec(), part);
    return part;
}

void readRawPart(const std::filesystem::path& path, RawBtf& raw, RawPartInfo* info) {
    const RawReader reader{path.string()};
    auto in = reader.open();
    RawPartInfo local;
    RawPartInfo& part = info ? *info : local;
    part.resolution = reader.readHeader(in->spec(), &part.scene);
    reader.readSlice(in->spec(), part);
    if (raw.resolution == 0) raw = RawBtf(part.resolution);
    if (raw.resolution != part.resolution)
        throw reader.fail("has resolution " + std::to_string(part.resolution) + ", expected " +
                          std::to_string(raw.resolution));
    reader.readParts(*in, part.views, raw);
}

}  // namespace btf
