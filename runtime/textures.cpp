#include "runtime/textures.h"

#include "core/error.h"

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <tuple>

namespace btf {
namespace {

const char* const kUnitNames[kUnitCount] = {
    "TEX_RELIEF", "TEX_AMBIENT",  "TEX_DIFFUSE", "TEX_SPECULAR",     "TEX_EIGEN",     "TEX_WEIGHT",
    "TEX_MEAN",   "TEX_MEAN_FIT", "TEX_INDEX",   "TEX_INDEX_WEIGHT", "TEX_PROJECTION"};

// Ta, Td and Ts: the textures the relief renderer may read mipmapped (TextureFilter::Mipmap).
bool isColourUnit(int unit) {
    return unit == kUnitAmbient || unit == kUnitDiffuse || unit == kUnitSpecular;
}

// A full chain down to 1 x 1: 1 + floor(log2(max(width, height))).
int mipLevelCount(int width, int height) {
    int levels = 1;
    for (int side = std::max(width, height); side > 1; side >>= 1) ++levels;
    return levels;
}

}  // namespace

std::vector<std::string> textureUnitDefines() {
    std::vector<std::string> defines;
    for (int unit = 0; unit < kUnitCount; ++unit)
        defines.push_back(std::string(kUnitNames[unit]) + " " + std::to_string(unit));
    return defines;
}

namespace {

GlStorage unorm8Storage(int channels) {
    static const GLenum kUnorm8[] = {GL_R8, GL_RG8, GL_RGB8, GL_RGBA8};
    return {kUnorm8[channels - 1], GL_UNSIGNED_BYTE, 1, "unorm8"};
}

GlStorage glStorage(PartEncoding encoding, int channels) {
    static const GLenum kFloat[] = {GL_R32F, GL_RG32F, GL_RGB32F, GL_RGBA32F};
    static const GLenum kHalf[] = {GL_R16F, GL_RG16F, GL_RGB16F, GL_RGBA16F};
    static const GLenum kUnorm16[] = {GL_R16, GL_RG16, GL_RGB16, GL_RGBA16};
    switch (encoding) {
        case PartEncoding::Half:
            return {kHalf[channels - 1], GL_HALF_FLOAT, 2, "half"};
        case PartEncoding::Unorm16:
            return {kUnorm16[channels - 1], GL_UNSIGNED_SHORT, 2, "unorm16"};
        case PartEncoding::Srgb8:
            // srgb8 maps have 3 or 4 channels (core/package_storage.h colourMapEncoding)
            return {channels == 4 ? GLenum(GL_SRGB8_ALPHA8) : GLenum(GL_SRGB8), GL_UNSIGNED_BYTE, 1,
                    "srgb8"};
        case PartEncoding::Unorm8:
            return unorm8Storage(channels);
        default:
            return {kFloat[channels - 1], GL_FLOAT, 4, "float"};
    }
}

// The first `channels` channels of `image`, converted for `type`: unsigned bytes and shorts
// are the codes of unsigned normalized values (value x 255 or x 65535 is an integer, exactly
// so for what compact storage keeps), halves and floats the values.
std::vector<unsigned char> clientData(const Image& image, int channels, GLenum type, bool srgb) {
    const size_t count = image.texelCount() * size_t(channels);
    std::vector<unsigned char> bytes;
    if (type == GL_FLOAT) bytes.resize(count * sizeof(float));
    if (type == GL_UNSIGNED_SHORT || type == GL_HALF_FLOAT) bytes.resize(count * sizeof(uint16_t));
    if (type == GL_UNSIGNED_BYTE) bytes.resize(count);
    for (size_t i = 0; i < count; ++i) {
        const int c = int(i % size_t(channels));
        const float v = image.data[(i / size_t(channels)) * size_t(image.channels) + size_t(c)];
        if (type == GL_FLOAT) {
            std::memcpy(&bytes[i * sizeof(float)], &v, sizeof(float));
        } else if (type == GL_HALF_FLOAT) {
            // the values are halves (compact storage): exact, and cheaper here than in the driver
            const uint16_t bits = Imath::half(v).bits();
            std::memcpy(&bytes[i * sizeof(uint16_t)], &bits, sizeof(uint16_t));
        } else if (type == GL_UNSIGNED_SHORT) {
            const uint16_t code = unorm16Code(v);
            std::memcpy(&bytes[i * sizeof(uint16_t)], &code, sizeof(uint16_t));
        } else {
            bytes[i] = srgb && c < 3 ? srgb8Code(v) : unorm8Code(v);
        }
    }
    return bytes;
}

// Value i of client data of `type` (8-bit: sRGB codes where `srgb`, else code / 255).
float clientValue(const void* data, size_t i, GLenum type, bool srgb) {
    if (type == GL_HALF_FLOAT) {
        Imath::half h;
        uint16_t bits = 0;
        std::memcpy(&bits, static_cast<const uint16_t*>(data) + i, sizeof(bits));
        h.setBits(bits);
        return float(h);
    }
    const int code = static_cast<const uint8_t*>(data)[i];
    return srgb ? srgb8Value(code) : unorm8Value(code);
}

void setClientValue(std::vector<unsigned char>& bytes, size_t i, float v, GLenum type, bool srgb) {
    if (type == GL_HALF_FLOAT) {
        const uint16_t bits = Imath::half(v).bits();
        std::memcpy(&bytes[i * sizeof(uint16_t)], &bits, sizeof(bits));
    } else {
        bytes[i] = srgb ? srgb8Code(v) : unorm8Code(v);
    }
}

// One mip level from the one above (w x h, linear values): each texel the bilinear sample at
// its centre, which for an even side is the mean of the 2 x 2 texels above it, as
// glGenerateMipmap filters; neighbours past an edge wrap when the texture is tiled.
std::vector<float> nextMipLevel(const std::vector<float>& above, int w, int h, int channels,
                                bool wrap) {
    const int nw = std::max(w / 2, 1), nh = std::max(h / 2, 1);
    std::vector<float> level(size_t(nw) * size_t(nh) * size_t(channels));
    const auto index = [&](int i, int n) {
        return wrap ? (i % n + n) % n : std::clamp(i, 0, n - 1);
    };
    for (int y = 0; y < nh; ++y) {
        const double py = (y + 0.5) * h / nh - 0.5;
        const int y0 = int(std::floor(py));
        const double fy = py - y0;
        for (int x = 0; x < nw; ++x) {
            const double px = (x + 0.5) * w / nw - 0.5;
            const int x0 = int(std::floor(px));
            const double fx = px - x0;
            const size_t a = (size_t(index(y0, h)) * w + size_t(index(x0, w))) * channels;
            const size_t b = (size_t(index(y0, h)) * w + size_t(index(x0 + 1, w))) * channels;
            const size_t c = (size_t(index(y0 + 1, h)) * w + size_t(index(x0, w))) * channels;
            const size_t d = (size_t(index(y0 + 1, h)) * w + size_t(index(x0 + 1, w))) * channels;
            for (int k = 0; k < channels; ++k) {
                const double top = above[a + k] * (1 - fx) + above[b + k] * fx;
                const double bottom = above[c + k] * (1 - fx) + above[d + k] * fx;
                level[(size_t(y) * nw + x) * channels + k] = float(top * (1 - fy) + bottom * fy);
            }
        }
    }
    return level;
}

// Levels 1.. of an 8- or 16-bit colour map's chain, filtered in linear values (sRGB codes
// decoded) and encoded as level 0 is. Made here rather than by glGenerateMipmap, for which
// llvmpipe compiles a shader per format, costing a fresh process more than the rest of the load.
void uploadMipChain(const TextureInfo& t, const GlStorage& storage, const void* data, bool wrap) {
    static const GLenum kFormat[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
    const bool srgb = storage.internal == GL_SRGB8 || storage.internal == GL_SRGB8_ALPHA8;
    const auto srgbChannel = [&](size_t i) { return srgb && int(i % size_t(t.channels)) < 3; };
    std::vector<float> level(size_t(t.width) * size_t(t.height) * size_t(t.channels));
    for (size_t i = 0; i < level.size(); ++i)
        level[i] = clientValue(data, i, storage.type, srgbChannel(i));
    int w = t.width, h = t.height;
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (int l = 1; l < t.levels; ++l) {
        level = nextMipLevel(level, w, h, t.channels, wrap);
        w = std::max(w / 2, 1);
        h = std::max(h / 2, 1);
        std::vector<unsigned char> bytes(level.size() * storage.channel_bytes);
        for (size_t i = 0; i < level.size(); ++i)
            setClientValue(bytes, i, level[i], storage.type, srgbChannel(i));
        glTextureSubImage2D(t.id, l, 0, 0, w, h, kFormat[t.channels - 1], storage.type,
                            bytes.data());
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
}

// Part `name`'s stored texels (a package read with PackageForm::Stored), or null.
const StoredTexels* storedPart(const Package& package, const std::string& name) {
    const auto it = package.stored.find(name);
    return it == package.stored.end() ? nullptr : &it->second;
}

bool hasPart(const Package& package, const std::string& name, const Image& image) {
    return !image.empty() || storedPart(package, name);
}

}  // namespace

PackageTextures::PackageTextures(const Package& package)
    : info_(package.info), layout_(packageLayout(package.info)) {
    if (const StoredTexels* relief = storedPart(package, "relief"))
        storedRelief(*relief);
    else
        floatRelief(package.relief);
    const Image* maps[3] = {&package.ambient, &package.diffuse, &package.specular};
    for (int m = 0; m < 3; ++m) {
        const PartEncoding e = package.info.colour_encoding[size_t(m)];
        const char* name = m == 0 ? "ambient" : m == 1 ? "diffuse" : "specular";
        if (const StoredTexels* t = storedPart(package, name))
            uploadStored(name, kUnitAmbient + m, *t, glStorage(e, t->channels));
        else
            upload(name, kUnitAmbient + m, *maps[m], glStorage(e, maps[m]->channels),
                   maps[m]->channels);
    }
    has_btf_ =
        !package.mean.empty() && hasPart(package, "eigen", package.eigen) &&
        hasPart(package, "weight", package.weight) && hasPart(package, "index", package.index) &&
        hasPart(package, "index_weight", package.index_weight) && !package.projection.empty();
    if (has_btf_) uploadBtf(package);
    if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
        char code[16];
        std::snprintf(code, sizeof(code), "0x%04X", unsigned(error));
        throw Error(std::string("package textures: GL error ") + code + " during upload");
    }
}

// Height and cone ratio only: the shaders derive the slopes (relief_common.glsl
// reliefSlopes).
void PackageTextures::floatRelief(const Image& relief) {
    if (relief.empty() || relief.channels != 4)
        throw Error("package: the relief part is missing or not RGBA");
    relief_width_ = relief.width;
    relief_height_ = relief.height;
    min_height_ = 1.0f;
    max_height_ = 0.0f;
    for (size_t t = 0; t < relief.texelCount(); ++t) {
        const float h = relief.data[t * 4];
        min_height_ = std::min(min_height_, h);
        max_height_ = std::max(max_height_, h);
    }
    const bool compact = info_.storage == PackageStorage::Compact;
    upload("relief", kUnitRelief, relief,
           glStorage(compact ? PartEncoding::Unorm16 : PartEncoding::Float, 2), 2);
}

void PackageTextures::storedRelief(const StoredTexels& relief) {
    if (relief.encoding != PartEncoding::Unorm16 || relief.channels != 2)
        throw Error("package: the stored relief part is not unorm16 height and cone ratio");
    relief_width_ = relief.width;
    relief_height_ = relief.height;
    uint16_t low = 65535, high = 0;
    for (size_t t = 0; t < size_t(relief.width) * size_t(relief.height); ++t) {
        uint16_t code = 0;
        std::memcpy(&code, &relief.data[t * 4], sizeof(code));
        low = std::min(low, code);
        high = std::max(high, code);
    }
    min_height_ = std::min(unorm16Value(low), 1.0f);
    max_height_ = std::max(unorm16Value(high), 0.0f);
    uploadStored("relief", kUnitRelief, relief, glStorage(PartEncoding::Unorm16, 2));
}

void PackageTextures::uploadBtf(const Package& package) {
    const bool compact = package.info.storage == PackageStorage::Compact;
    const PartEncoding pca = compact ? PartEncoding::Half : PartEncoding::Float;
    for (const auto& [name, image, unit] : {std::tuple{"eigen", &package.eigen, kUnitEigen},
                                            std::tuple{"weight", &package.weight, kUnitWeight}}) {
        if (const StoredTexels* t = storedPart(package, name))
            uploadStored(name, unit, *t, glStorage(pca, 4));
        else
            upload(name, unit, *image, glStorage(pca, 4), 4);
    }
    upload("mean", kUnitMean, package.mean, glStorage(PartEncoding::Float, 3), 3);
    if (package.mean_fit) {
        has_mean_fit_ = true;
        upload("mean_fit", kUnitMeanFit, meanFitImage(*package.mean_fit),
               glStorage(PartEncoding::Float, 3), 3);
    }
    // Direction indices 0..80 as 8-bit codes (btf_common.glsl nearestThree scales them back);
    // the compact weights are multiples of 1/255 (compactIndexMaps).
    if (const StoredTexels* t = storedPart(package, "index")) {
        uploadStored("index", kUnitIndex, *t, unorm8Storage(3));
    } else {
        Image codes = package.index;
        for (float& v : codes.data) v /= 255.0f;
        upload("index", kUnitIndex, codes, unorm8Storage(3), 3);
    }
    if (const StoredTexels* t = storedPart(package, "index_weight"))
        uploadStored("index_weight", kUnitIndexWeight, *t, unorm8Storage(3));
    else
        upload("index_weight", kUnitIndexWeight, package.index_weight,
               compact ? unorm8Storage(3) : glStorage(PartEncoding::Float, 3), 3);
    upload("projection", kUnitProjection, package.projection, glStorage(PartEncoding::Float, 3), 3);
}

PackageTextures::~PackageTextures() {
    for (const TextureInfo& t : textures_) glDeleteTextures(1, &t.id);
}

void PackageTextures::upload(const std::string& name, int unit, const Image& image,
                             const GlStorage& storage, int channels) {
    if (image.empty()) throw Error("package: part '" + name + "' is empty");
    if (channels < 1 || channels > 4 || channels > image.channels)
        throw Error("package: part '" + name + "' has " + std::to_string(image.channels) +
                    " channels (1 to 4 upload)");
    const std::vector<unsigned char> data =
        clientData(image, channels, storage.type,
                   storage.internal == GL_SRGB8 || storage.internal == GL_SRGB8_ALPHA8);
    create(name, unit, image.width, image.height, channels, storage, data.data());
}

void PackageTextures::uploadStored(const std::string& name, int unit, const StoredTexels& texels,
                                   const GlStorage& storage) {
    if (texels.empty() || texels.channels < 1 || texels.channels > 4 ||
        storedChannelBytes(texels.encoding) != storage.channel_bytes)
        throw Error("package: stored part '" + name + "' does not fit its texture format");
    create(name, unit, texels.width, texels.height, texels.channels, storage, texels.data.get());
}

void PackageTextures::create(const std::string& name, int unit, int width, int height, int channels,
                             const GlStorage& storage, const void* data) {
    static const GLenum kFormat[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
    TextureInfo t;
    t.name = name;
    t.unit = unit;
    t.width = width;
    t.height = height;
    t.channels = channels;
    t.format = storage.name;
    const bool mipmapped = isColourUnit(unit);
    t.levels = mipmapped ? mipLevelCount(width, height) : 1;
    t.bytes = 0;
    for (int level = 0; level < t.levels; ++level)
        t.bytes += size_t(std::max(width >> level, 1)) * size_t(std::max(height >> level, 1)) *
                   size_t(channels) * storage.channel_bytes;
    glCreateTextures(GL_TEXTURE_2D, 1, &t.id);
    glTextureStorage2D(t.id, t.levels, storage.internal, width, height);
    // Rows of bytes and shorts are no multiple of 4 in general.
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(t.id, 0, 0, 0, width, height, kFormat[channels - 1], storage.type, data);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (mipmapped) {
        // Level 0 stays the package's texels (texelFetch reads level 0 only); the coarser
        // levels are a 2 x 2 box filter, read only by textureGrad under
        // TextureFilter::Mipmap. Tiled textures wrap, so their pyramids filter across the
        // seam like the surface does.
        if (storage.type == GL_FLOAT)
            glGenerateTextureMipmap(t.id);
        else
            uploadMipChain(t, storage, data, info_.tiled);
        glTextureParameteri(t.id, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        glTextureParameteri(t.id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        const GLint wrap = info_.tiled ? GL_REPEAT : GL_CLAMP_TO_EDGE;
        glTextureParameteri(t.id, GL_TEXTURE_WRAP_S, wrap);
        glTextureParameteri(t.id, GL_TEXTURE_WRAP_T, wrap);
    } else {
        // texelFetch ignores filtering; of these only the weight map is ever filtered
        // (WeightFilter::Linear, with coordinates clamped inside its tiles).
        const GLint filter = unit == kUnitWeight ? GL_LINEAR : GL_NEAREST;
        glTextureParameteri(t.id, GL_TEXTURE_MIN_FILTER, filter);
        glTextureParameteri(t.id, GL_TEXTURE_MAG_FILTER, filter);
        glTextureParameteri(t.id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(t.id, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    textures_.push_back(t);
}

void PackageTextures::bind() const {
    for (const TextureInfo& t : textures_) glBindTextureUnit(GLuint(t.unit), t.id);
}

size_t PackageTextures::totalBytes() const {
    size_t total = 0;
    for (const TextureInfo& t : textures_) total += t.bytes;
    return total;
}

std::string textureTable(const std::vector<TextureInfo>& textures) {
    std::ostringstream out;
    char line[160];
    std::snprintf(line, sizeof(line), "%-14s %8s %7s %12s %6s %14s\n", "texture", "channels",
                  "format", "resolution", "levels", "size [bytes]");
    out << line;
    size_t total = 0;
    for (const TextureInfo& t : textures) {
        const std::string resolution = std::to_string(t.width) + "x" + std::to_string(t.height);
        std::snprintf(line, sizeof(line), "%-14s %8d %7s %12s %6d %14zu\n", t.name.c_str(),
                      t.channels, t.format.c_str(), resolution.c_str(), t.levels, t.bytes);
        out << line;
        total += t.bytes;
    }
    std::snprintf(line, sizeof(line), "%-14s %8s %7s %12s %6s %14zu\n", "total", "", "", "", "",
                  total);
    out << line;
    return out.str();
}

nlohmann::json textureJson(const std::vector<TextureInfo>& textures) {
    nlohmann::json list = nlohmann::json::array();
    size_t total = 0;
    for (const TextureInfo& t : textures) {
        list.push_back({{"name", t.name},
                        {"channels", t.channels},
                        {"format", t.format},
                        {"width", t.width},
                        {"height", t.height},
                        {"levels", t.levels},
                        {"bytes", t.bytes}});
        total += t.bytes;
    }
    return {{"textures", list}, {"total_bytes", total}};
}

}  // namespace btf
