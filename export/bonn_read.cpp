// Our reader of Bonn's DFMF file (layout: export/bonn_btf.h).
#include "export/bonn_read.h"

#include "core/error.h"

#include <Imath/half.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the file is little-endian and read by copying into host values");

namespace btf {
namespace {

class ByteReader {
public:
    ByteReader(const uint8_t* data, size_t size, const std::string& where)
        : data_(data), size_(size), where_(where) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw Error(where_ + ": " + what + " (byte " + std::to_string(pos_) + ")");
    }
    void need(uint64_t bytes, const char* what) const {
        if (bytes > size_ - pos_) fail(std::string("truncated: ") + what + " missing");
    }
    template <typename T>
    T get(const char* what) {
        need(sizeof(T), what);
        T value;
        std::memcpy(&value, data_ + pos_, sizeof(T));
        pos_ += sizeof(T);
        return value;
    }
    float getFloat(const char* what) {
        const float v = get<float>(what);
        if (!std::isfinite(v)) fail(std::string("non-finite ") + what);
        return v;
    }
    std::string getText(uint64_t n, const char* what) {
        need(n, what);
        std::string s(reinterpret_cast<const char*>(data_ + pos_), size_t(n));
        pos_ += size_t(n);
        return s;
    }
    std::string getSized(const char* what) {
        const uint32_t n = get<uint32_t>(what);
        if (n > kBonnMaxText) fail(std::string(what) + " of " + std::to_string(n) + " bytes");
        return getText(n, what);
    }
    std::string getFixedText(const char* what) {
        std::string s = getText(kBonnTextLength, what);
        s.resize(std::strlen(s.c_str()));  // zero-padded
        return s;
    }
    size_t pos() const { return pos_; }
    size_t left() const { return size_ - pos_; }

private:
    const uint8_t* data_;
    size_t size_;
    size_t pos_ = 0;
    const std::string& where_;
};

void readMetaData(ByteReader& r, BonnBtf& btf) {
    const size_t start = r.pos();
    const uint32_t size = r.get<uint32_t>("meta-data size");
    btf.header_version = int(r.get<uint32_t>("header version"));
    if (btf.header_version < 1 || btf.header_version > kBonnHeaderVersion)
        r.fail("header version " + std::to_string(btf.header_version) + " (1 to 4 are read)");
    btf.measurement_setup = r.getFixedText("measurement setup");
    btf.image_sensor = r.getFixedText("image sensor");
    btf.light_source = r.getFixedText("light source");
    btf.ppmm = r.getFloat("ppmm");
    for (float& s : btf.rgb_scale) s = r.getFloat("RGB scale");
    if (btf.header_version > 1) btf.cosine_flag = r.get<uint32_t>("cosine flag") != 0;
    if (btf.header_version > 2) btf.xml = r.getSized("XML text");
    uint32_t channels = 3;
    if (btf.header_version > 3) channels = r.get<uint32_t>("channel count");
    if (channels < 1 || channels > kBonnMaxChannels)
        r.fail(std::to_string(channels) + " channels (1 to 64 are read)");
    btf.channels.assign(channels, {});
    static const char* kRgb[] = {"R", "G", "B"};
    for (uint32_t c = 0; c < channels; ++c)
        btf.channels[c].name = btf.header_version > 3 ? r.getSized("channel name") : kRgb[c];
    if (r.pos() - start != size)
        r.fail("the meta data says " + std::to_string(size) + " bytes but holds " +
               std::to_string(r.pos() - start));
}

std::array<float, 2> getDirection(ByteReader& r, const char* what) {
    const float theta = r.getFloat(what);
    return {theta, r.getFloat(what)};
}

void readSampling(ByteReader& r, BonnBtf& btf) {
    const uint32_t views = r.get<uint32_t>("view count");
    if (views < 1 || views > kBonnMaxDirections) r.fail(std::to_string(views) + " views");
    for (uint32_t v = 0; v < views; ++v) {
        r.need(12, "view direction");  // before growing the list: views is untrusted
        btf.views.push_back(getDirection(r, "view direction"));
        const uint32_t lights = r.get<uint32_t>("light count");
        if (lights < 1 || lights > kBonnMaxDirections) r.fail(std::to_string(lights) + " lights");
        if (v > 0 && lights != btf.lights.size())
            r.fail("view " + std::to_string(v) + " has " + std::to_string(lights) +
                   " lights, view 0 " + std::to_string(btf.lights.size()));
        r.need(uint64_t(lights) * 8, "light directions");
        for (uint32_t l = 0; l < lights; ++l) {
            const auto light = getDirection(r, "light direction");
            if (v == 0)
                btf.lights.push_back(light);
            else if (light != btf.lights[l])
                r.fail("view " + std::to_string(v) + "'s light " + std::to_string(l) +
                       " differs from view 0's");
        }
    }
    const uint32_t width = r.get<uint32_t>("width");
    const uint32_t height = r.get<uint32_t>("height");
    if (width < 1 || height < 1 || width > kBonnMaxSide || height > kBonnMaxSide)
        r.fail("texture size " + std::to_string(width) + " x " + std::to_string(height));
    btf.width = int(width);
    btf.height = int(height);
    if (!btf.rotations_flag) return;
    const uint32_t rotations = r.get<uint32_t>("rotation count");
    r.need(uint64_t(rotations) * 36, "rotations");
    btf.rotations.resize(rotations);
    for (auto& m : btf.rotations)
        for (float& v : m) v = r.getFloat("rotation");
}

void readScalars(ByteReader& r, int scalar_size, uint64_t count, std::vector<float>& out,
                 const char* what) {
    // count * scalar_size can pass 2^64 for a forged header: divide instead.
    if (count > uint64_t(r.left()) / uint64_t(scalar_size))
        r.fail(std::string("truncated: ") + what + " missing");
    out.resize(size_t(count));
    for (float& v : out) {
        if (scalar_size == 2) v = float(Imath::half(Imath::half::FromBits, r.get<uint16_t>(what)));
        if (scalar_size == 4) v = r.get<float>(what);
        if (scalar_size == 8) v = float(r.get<double>(what));
        if (!std::isfinite(v)) r.fail(std::string("non-finite value in ") + what);
    }
}

void readChannel(ByteReader& r, const BonnBtf& btf, BonnChannel& c) {
    c.scalar_size = r.get<uint8_t>("scalar size");
    if (c.scalar_size != 2 && c.scalar_size != 4 && c.scalar_size != 8)
        r.fail("channel " + c.name + ": scalar size " + std::to_string(c.scalar_size) +
               " (2, 4 or 8)");
    const uint32_t k = r.get<uint32_t>("component count");
    const uint32_t rows = r.get<uint32_t>("row count");
    const uint32_t columns = r.get<uint32_t>("column count");
    if (rows != btf.rows() || columns != btf.columns())
        r.fail("channel " + c.name + ": a " + std::to_string(rows) + " x " +
               std::to_string(columns) + " matrix, the sampling says " +
               std::to_string(btf.rows()) + " x " + std::to_string(btf.columns()));
    if (k < 1 || k > std::min(rows, columns))
        r.fail("channel " + c.name + ": " + std::to_string(k) + " components");
    c.components = int(k);
    readScalars(r, c.scalar_size, k, c.singular, "singular values");
    readScalars(r, c.scalar_size, uint64_t(rows) * k, c.u, "U");
    readScalars(r, c.scalar_size, uint64_t(columns) * k, c.sxv, "S x V");
}

}  // namespace

BonnBtf parseBonnBtf(const uint8_t* data, size_t size, const std::string& where) {
    ByteReader r(data, size, where);
    BonnBtf btf;
    if (r.getText(std::strlen(kBonnSignature), "signature") != kBonnSignature)
        r.fail("not a DFMF BTF (no !DFMF08FC signature)");
    btf.rotations_flag = r.left() > 0 && data[r.pos()] == 'R';
    if (btf.rotations_flag) r.get<char>("R");
    readMetaData(r, btf);
    readSampling(r, btf);
    r.get<uint32_t>("component count");  // the most of any channel: each channel says its own
    btf.color_model = r.get<int32_t>("colour model");
    for (float& v : btf.color_mean) v = r.getFloat("colour mean");
    for (float& v : btf.color_transform) v = r.getFloat("colour transform");
    for (BonnChannel& c : btf.channels) readChannel(r, btf, c);
    if (r.left() != 0) r.fail(std::to_string(r.left()) + " bytes after the last channel");
    return btf;
}

BonnBtf readBonnBtf(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string() + ": cannot open");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw Error(path.string() + ": cannot read");
    return parseBonnBtf(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(),
                        path.string());
}

}  // namespace btf
