#include "synth/raw_io.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/exr_header_check.h"
#include "core/limits.h"
#include "core/pixel_read.h"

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
// The default set's label in raw files (DirectionSet::fromAttribute reads it as that set);
// other sets write DirectionSet::attribute().
constexpr const char* kThesisDirectionSet =
    "thesis-81: theta 0,17,34,51,68,85 deg with 1,6,12,18,20,24 phi steps, theta-major";

std::string directionLabel(const DirectionSet& set) {
    return set.isThesis() ? kThesisDirectionSet : set.attribute();
}

// File part p: 0 the mask, else 1 + views[p - 1].
std::string partName(int part, const std::vector<int>& views) {
    if (part == 0) return "mask";
    char name[16];
    std::snprintf(name, sizeof(name), "view%02d", views[size_t(part - 1)]);
    return name;
}

std::vector<int> allViews(int count) {
    std::vector<int> views(static_cast<size_t>(count));
    for (int v = 0; v < count; ++v) views[size_t(v)] = v;
    return views;
}

std::string joinViews(const std::vector<int>& views) {
    std::string text;
    for (size_t i = 0; i < views.size(); ++i) text += (i ? "," : "") + std::to_string(views[i]);
    return text;
}

OIIO::ImageSpec partSpec(int part, const RawBtf& raw, const std::vector<int>& views,
                         const RawBtfInfo& info, const RawPartInfo* slice) {
    const int r = raw.resolution;
    const int side = rawMosaicTiles(raw.count()) * r;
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
        spec.attribute("btf:directions", directionLabel(raw.directions));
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

// A part's mosaic: `tiles` x `tiles` tiles of R x R pixels (rawMosaicTiles).
struct Mosaic {
    int tiles, r, channels;
    // Offset of row y of tile (index % tiles, index / tiles).
    size_t tileRow(int index, int y) const {
        const int side = tiles * r;
        const int x0 = (index % tiles) * r, y0 = (index / tiles) * r;
        return (size_t(y0 + y) * side + x0) * channels;
    }
};

void toMosaic(int index, const Mosaic& m, const float* tile, float* mosaic) {
    const size_t row = size_t(m.r) * m.channels;
    for (int y = 0; y < m.r; ++y)
        std::copy(tile + y * row, tile + (y + 1) * row, mosaic + m.tileRow(index, y));
}

void fromMosaic(int index, const Mosaic& mo, const float* mosaic, float* tile) {
    const size_t row = size_t(mo.r) * mo.channels;
    for (int y = 0; y < mo.r; ++y) {
        const float* m = mosaic + mo.tileRow(index, y);
        std::copy(m, m + row, tile + y * row);
    }
}

void writeRawFile(const std::filesystem::path& path, const RawBtf& raw, const RawBtfInfo& info,
                  const std::vector<int>& views, const RawPartInfo* slice) {
    const int r = raw.resolution, n = raw.count(), tiles = rawMosaicTiles(n);
    if (r < 1 || raw.rgb.size() != size_t(n) * size_t(n) * raw.pixelCount() * 3 ||
        raw.mask.size() != size_t(n) * raw.pixelCount())
        throw Error("cannot write " + path.string() +
                    ": the raw BTF's buffers do not match its resolution");
    AtomicFile file(path);
    auto out = OIIO::ImageOutput::create("exr");
    if (!out) throw Error("cannot write " + path.string() + ": " + OIIO::geterror());
    const int parts = 1 + int(views.size());
    std::vector<OIIO::ImageSpec> specs;
    for (int p = 0; p < parts; ++p) specs.push_back(partSpec(p, raw, views, info, slice));
    if (!out->supports("multiimage"))
        throw Error("cannot write " + path.string() +
                    ": this OpenImageIO cannot write multi-part EXR");
    const std::string temp = file.tempPath().string();
    if (!out->open(temp, parts, specs.data()))
        throw Error("cannot write " + path.string() + ": " + out->geterror());

    const int side = tiles * r;
    std::vector<float> mosaic(size_t(side) * side * 3);
    for (int p = 0; p < parts; ++p) {
        if (p > 0 && !out->open(temp, specs[size_t(p)], OIIO::ImageOutput::AppendSubimage))
            throw Error("cannot write " + path.string() + ": " + out->geterror());
        if (p == 0) {
            std::fill(mosaic.begin(), mosaic.end(), 0.0f);
            for (int v : views) toMosaic(v, {tiles, r, 1}, raw.viewMask(v), mosaic.data());
        } else {
            for (int l = 0; l < n; ++l)
                toMosaic(l, {tiles, r, 3}, raw.image(views[size_t(p - 1)], l), mosaic.data());
        }
        if (!out->write_image(OIIO::TypeDesc::FLOAT, mosaic.data()))
            throw Error("cannot write " + path.string() + ": " + out->geterror());
    }
    if (!out->close()) throw Error("cannot write " + path.string() + ": " + out->geterror());
    out.reset();
    checkExrWritten(file.tempPath(), "cannot write " + path.string());
    file.commit();
}

}  // namespace

void writeRawBtf(const std::filesystem::path& path, const RawBtf& raw, const RawBtfInfo& info) {
    writeRawFile(path, raw, info, allViews(raw.count()), nullptr);
}

void writeRawPart(const std::filesystem::path& path, const RawBtf& raw, const RawPartInfo& info) {
    if (info.views.empty() || !std::is_sorted(info.views.begin(), info.views.end()) ||
        info.views.front() < 0 || info.views.back() >= raw.count())
        throw Error("cannot write " + path.string() +
                    ": the slice's views are not ascending in 0.." +
                    std::to_string(raw.count() - 1));
    writeRawFile(path, raw, info.scene, info.views, &info);
}

namespace {

struct RawReader {
    std::string name;  // the file, for messages
    Error fail(const std::string& what) const { return Error("raw BTF " + name + ": " + what); }

    // Format, version, resolution and direction set of part 0; returns R.
    int readHeader(const OIIO::ImageSpec& first, RawBtfInfo* info, DirectionSet& set) const {
        try {
            // A file without the attribute predates direction sets: the thesis's.
            if (first.find_attribute("btf:directions"))
                set = DirectionSet::fromAttribute(first.get_string_attribute("btf:directions"));
        } catch (const Error& e) {
            throw fail(e.what());
        }
        if (set.isThesis()) set = DirectionSet::thesis();
        const double n = set.count();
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
        // The reader allocates a whole RawBtf at R: refused before that when the file is too
        // small to hold R (core/limits.h), so a forged header cannot claim terabytes.
        std::error_code ec;
        const double bytes = n * (n * 3 + 1) * r * r * 4;
        if (!fileCanHold(bytes, double(std::filesystem::file_size(name, ec))))
            throw fail("btf:resolution " + std::to_string(r) +
                       " needs more data than the file's size can hold (truncated or corrupt?)");
        if (info) {
            info->scene_json = first.get_string_attribute("btf:scene");
            info->seed =
                std::strtoull(first.get_string_attribute("btf:seed", "0").c_str(), nullptr, 10);
        }
        return r;
    }

    // The slice attributes of a partial raw BTF: "I/N" with 0 <= I < N and the views of it.
    void readSlice(const OIIO::ImageSpec& first, RawPartInfo& info, int count) const {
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
            if (end != views.c_str() + comma || v < 0 || v >= count ||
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
        const int r = raw.resolution, tiles = rawMosaicTiles(raw.count()), side = tiles * r;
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
        if (!readPixels(in, p, OIIO::TypeDesc::FLOAT, mosaic.data()))
            throw fail("cannot read part " + part + ": " + in.geterror());
        checkValues(part, p == 0, mosaic.data(), size_t(side) * side * channels);
        if (p == 0) {
            for (int v : views) fromMosaic(v, {tiles, r, 1}, mosaic.data(), raw.viewMask(v));
        } else {
            for (int l = 0; l < raw.count(); ++l)
                fromMosaic(l, {tiles, r, 3}, mosaic.data(), raw.image(views[size_t(p - 1)], l));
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
        const int side = rawMosaicTiles(raw.count()) * raw.resolution;
        std::vector<float> mosaic(size_t(side) * side * 3);
        const int parts = 1 + int(views.size());
        for (int p = 0; p < parts; ++p) readPart(in, p, views, raw, mosaic);
        if (in.seek_subimage(parts, 0))
            throw fail("has more than " + std::to_string(parts) + " parts");
    }

    std::unique_ptr<OIIO::ImageInput> open() const {
        if (!std::filesystem::exists(name)) throw fail("file not found");
        checkExrHeaders(name, "raw BTF " + name);
        auto in = OIIO::ImageInput::open(name);
        if (!in) throw fail("cannot open: " + OIIO::geterror());
        return in;
    }
};

}  // namespace

RawBtf readRawBtf(const std::filesystem::path& path, RawBtfInfo* info) {
    const RawReader reader{path.string()};
    auto in = reader.open();
    DirectionSet set;
    const int r = reader.readHeader(in->spec(), info, set);
    if (in->spec().find_attribute("btf:views"))
        throw reader.fail("is slice " + std::string(in->spec().get_string_attribute("btf:slice")) +
                          " of a raw BTF: combine the slices with btf-synth merge");
    RawBtf raw(r, set);
    reader.readParts(*in, allViews(set.count()), raw);
    return raw;
}

RawPartInfo readRawPartHeader(const std::filesystem::path& path) {
    const RawReader reader{path.string()};
    auto in = reader.open();
    RawPartInfo part;
    DirectionSet set;
    part.resolution = reader.readHeader(in->spec(), &part.scene, set);
    reader.readSlice(in->spec(), part, set.count());
    return part;
}

void readRawPart(const std::filesystem::path& path, RawBtf& raw, RawPartInfo* info) {
    const RawReader reader{path.string()};
    auto in = reader.open();
    RawPartInfo local;
    RawPartInfo& part = info ? *info : local;
    DirectionSet set;
    part.resolution = reader.readHeader(in->spec(), &part.scene, set);
    reader.readSlice(in->spec(), part, set.count());
    if (raw.resolution == 0) raw = RawBtf(part.resolution, set);
    if (raw.resolution != part.resolution)
        throw reader.fail("has resolution " + std::to_string(part.resolution) + ", expected " +
                          std::to_string(raw.resolution));
    if (raw.directions != set) throw reader.fail("has another direction set than the other slices");
    reader.readParts(*in, part.views, raw);
}

}  // namespace btf
