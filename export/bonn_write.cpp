// Writer of Bonn's DFMF file (layout: export/bonn_btf.h).
#include "export/bonn_btf.h"

#include "core/atomic_file.h"
#include "core/error.h"

#include <Imath/half.h>

#include <cstring>
#include <fstream>

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the file is little-endian and written by copying host values");

namespace btf {
namespace {

class ByteWriter {
public:
    template <typename T>
    void put(T value) {
        char bytes[sizeof(T)];
        std::memcpy(bytes, &value, sizeof(T));
        out_.append(bytes, sizeof(T));
    }
    void putBytes(const std::string& s) { out_.append(s); }
    void putFixedText(const std::string& s, const char* what) {
        if (s.size() > size_t(kBonnTextLength))
            throw Error(std::string("Bonn BTF: ") + what + " is longer than 80 bytes");
        std::string padded = s;
        padded.resize(kBonnTextLength, '\0');
        out_.append(padded);
    }
    void putSized(const std::string& s) {
        put(uint32_t(s.size()));
        out_.append(s);
    }
    void putScalar(float v, int scalar_size) {
        if (scalar_size == 2) put(Imath::half(v).bits());
        if (scalar_size == 4) put(v);
        if (scalar_size == 8) put(double(v));
    }
    size_t size() const { return out_.size(); }
    std::string& bytes() { return out_; }

private:
    std::string out_;
};

void putMetaData(ByteWriter& w, const BonnBtf& btf) {
    ByteWriter meta;
    meta.put(uint32_t(0));  // the size, filled in below
    meta.put(uint32_t(btf.header_version));
    meta.putFixedText(btf.measurement_setup, "the measurement setup");
    meta.putFixedText(btf.image_sensor, "the image sensor");
    meta.putFixedText(btf.light_source, "the light source");
    meta.put(btf.ppmm);
    for (float s : btf.rgb_scale) meta.put(s);
    if (btf.header_version > 1) meta.put(uint32_t(btf.cosine_flag ? 1 : 0));
    if (btf.header_version > 2) meta.putSized(btf.xml);
    if (btf.header_version > 3) {
        meta.put(uint32_t(btf.channels.size()));
        for (const BonnChannel& c : btf.channels) meta.putSized(c.name);
    } else if (btf.channels.size() != 3) {
        throw Error("Bonn BTF: a header before version 4 holds exactly 3 channels");
    }
    const uint32_t size = uint32_t(meta.size());
    std::memcpy(meta.bytes().data(), &size, sizeof(size));
    w.putBytes(meta.bytes());
}

void putSampling(ByteWriter& w, const BonnBtf& btf) {
    w.put(uint32_t(btf.views.size()));
    for (const auto& view : btf.views) {
        w.put(view[0]);
        w.put(view[1]);
        w.put(uint32_t(btf.lights.size()));
        for (const auto& light : btf.lights) {
            w.put(light[0]);
            w.put(light[1]);
        }
    }
    w.put(uint32_t(btf.width));
    w.put(uint32_t(btf.height));
    if (btf.rotations_flag) {
        w.put(uint32_t(btf.rotations.size()));
        for (const auto& m : btf.rotations)
            for (float v : m) w.put(v);
    } else if (!btf.rotations.empty()) {
        throw Error("Bonn BTF: rotations need the R signature");
    }
}

void putChannel(ByteWriter& w, const BonnBtf& btf, const BonnChannel& c) {
    const size_t k = size_t(c.components);
    if (c.scalar_size != 2 && c.scalar_size != 4 && c.scalar_size != 8)
        throw Error("Bonn BTF: scalar size " + std::to_string(c.scalar_size) +
                    " (2, 4 or 8 bytes)");
    if (c.singular.size() != k || c.u.size() != btf.rows() * k || c.sxv.size() != btf.columns() * k)
        throw Error("Bonn BTF: channel " + c.name + "'s matrices disagree with its " +
                    std::to_string(k) + " components");
    w.put(uint8_t(c.scalar_size));
    w.put(uint32_t(k));
    w.put(uint32_t(btf.rows()));
    w.put(uint32_t(btf.columns()));
    for (float v : c.singular) w.putScalar(v, c.scalar_size);
    for (float v : c.u) w.putScalar(v, c.scalar_size);
    for (float v : c.sxv) w.putScalar(v, c.scalar_size);
}

}  // namespace

float bonnValue(const BonnBtf& btf, int channel, int view, int light, int x, int y) {
    const BonnChannel& c = btf.channels[size_t(channel)];
    const size_t k = size_t(c.components);
    const float* u = &c.u[(size_t(view) * btf.lights.size() + size_t(light)) * k];
    const float* sxv = &c.sxv[(size_t(y) * size_t(btf.width) + size_t(x)) * k];
    float sum = 0.0f;
    for (size_t j = 0; j < k; ++j) sum += u[j] * sxv[j];
    return sum;
}

std::string serializeBonnBtf(const BonnBtf& btf) {
    ByteWriter w;
    w.putBytes(kBonnSignature);
    if (btf.rotations_flag) w.put('R');
    putMetaData(w, btf);
    putSampling(w, btf);
    uint32_t most = 0;
    for (const BonnChannel& c : btf.channels) most = std::max(most, uint32_t(c.components));
    w.put(most);
    w.put(int32_t(btf.color_model));
    for (float v : btf.color_mean) w.put(v);
    for (float v : btf.color_transform) w.put(v);
    for (const BonnChannel& c : btf.channels) putChannel(w, btf, c);
    return std::move(w.bytes());
}

void writeBonnBtf(const std::filesystem::path& path, const BonnBtf& btf) {
    const std::string bytes = serializeBonnBtf(btf);
    AtomicFile file(path);
    std::ofstream out(file.tempPath(), std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();  // a full disk may show only when the last buffer is flushed
    if (!out) throw Error("cannot write " + path.string());
    file.commit();
}

}  // namespace btf
