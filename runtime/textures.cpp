#include "runtime/textures.h"

#include "core/error.h"

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>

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

}  // namespace

PackageTextures::PackageTextures(const Package& package)
    : info_(package.info),
      layout_(packageLayout(package.info.level_sizes, package.info.components)) {
    if (package.relief.empty() || package.relief.channels != 4)
        throw Error("package: the relief part is missing or not RGBA");
    relief_width_ = package.relief.width;
    relief_height_ = package.relief.height;
    min_height_ = 1.0f;
    max_height_ = 0.0f;
    for (size_t t = 0; t < package.relief.texelCount(); ++t) {
        const float h = package.relief.data[t * 4];
        min_height_ = std::min(min_height_, h);
        max_height_ = std::max(max_height_, h);
    }
    const bool compact = package.info.storage == PackageStorage::Compact;
    // Height and cone ratio only: the shaders derive the slopes (relief_common.glsl
    // reliefSlopes).
    upload("relief", kUnitRelief, package.relief,
           glStorage(compact ? PartEncoding::Unorm16 : PartEncoding::Float, 2), 2);
    const Image* maps[3] = {&package.ambient, &package.diffuse, &package.specular};
    for (int m = 0; m < 3; ++m) {
        const PartEncoding e = package.info.colour_encoding[size_t(m)];
        upload(m == 0   ? "ambient"
               : m == 1 ? "diffuse"
                        : "specular",
               kUnitAmbient + m, *maps[m], glStorage(e, maps[m]->channels), maps[m]->channels);
    }
    has_btf_ = !package.mean.empty() && !package.eigen.empty() && !package.weight.empty() &&
               !package.index.empty() && !package.index_weight.empty() &&
               !package.projection.empty();
    if (has_btf_) uploadBtf(package);
    if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
        char code[16];
        std::snprintf(code, sizeof(code), "0x%04X", unsigned(error));
        throw Error(std::string("package textures: GL error ") + code + " during upload");
    }
}

void PackageTextures::uploadBtf(const Package& package) {
    const bool compact = package.info.storage == PackageStorage::Compact;
    const PartEncoding pca = compact ? PartEncoding::Half : PartEncoding::Float;
    upload("eigen", kUnitEigen, package.eigen, glStorage(pca, 4), 4);
    upload("weight", kUnitWeight, package.weight, glStorage(pca, 4), 4);
    upload("mean", kUnitMean, package.mean, glStorage(PartEncoding::Float, 3), 3);
    if (package.mean_fit) {
        has_mean_fit_ = true;
        upload("mean_fit", kUnitMeanFit, meanFitImage(*package.mean_fit),
               glStorage(PartEncoding::Float, 3), 3);
    }
    // Direction indices 0..80 as 8-bit codes (btf_common.glsl nearestThree scales them back);
    // the compact weights are multiples of 1/255 (compactIndexMaps).
    Image codes = package.index;
    for (float& v : codes.data) v /= 255.0f;
    upload("index", kUnitIndex, codes, unorm8Storage(3), 3);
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
    static const GLenum kFormat[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
    if (channels < 1 || channels > 4 || channels > image.channels)
        throw Error("package: part '" + name + "' has " + std::to_string(image.channels) +
                    " channels (1 to 4 upload)");
    TextureInfo t;
    t.name = name;
    t.unit = unit;
    t.width = image.width;
    t.height = image.height;
    t.channels = channels;
    t.format = storage.name;
    const bool mipmapped = isColourUnit(unit);
    t.levels = mipmapped ? mipLevelCount(image.width, image.height) : 1;
    t.bytes = 0;
    for (int level = 0; level < t.levels; ++level)
        t.bytes += size_t(std::max(image.width >> level, 1)) *
                   size_t(std::max(image.height >> level, 1)) * size_t(channels) *
                   storage.channel_bytes;
    const std::vector<unsigned char> data =
        clientData(image, channels, storage.type,
                   storage.internal == GL_SRGB8 || storage.internal == GL_SRGB8_ALPHA8);
    glCreateTextures(GL_TEXTURE_2D, 1, &t.id);
    glTextureStorage2D(t.id, t.levels, storage.internal, image.width, image.height);
    // Rows of bytes and shorts are no multiple of 4 in general.
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(t.id, 0, 0, 0, image.width, image.height, kFormat[channels - 1],
                        storage.type, data.data());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (mipmapped) {
        // Level 0 stays the package's texels (texelFetch reads level 0 only); the coarser
        // levels are the driver's 2 x 2 box filter, read only by textureGrad under
        // TextureFilter::Mipmap. Tiled textures wrap, so their pyramids filter across the
        // seam like the surface does.
        glGenerateTextureMipmap(t.id);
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
