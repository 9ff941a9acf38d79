#include "runtime/textures.h"

#include "core/error.h"

#include <algorithm>
#include <cstdio>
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
    upload("relief", kUnitRelief, package.relief);
    upload("ambient", kUnitAmbient, package.ambient);
    upload("diffuse", kUnitDiffuse, package.diffuse);
    upload("specular", kUnitSpecular, package.specular);
    has_btf_ = !package.mean.empty() && !package.eigen.empty() && !package.weight.empty() &&
               !package.index.empty() && !package.index_weight.empty() &&
               !package.projection.empty();
    if (has_btf_) {
        upload("eigen", kUnitEigen, package.eigen);
        upload("weight", kUnitWeight, package.weight);
        upload("mean", kUnitMean, package.mean);
        if (package.mean_fit) {
            has_mean_fit_ = true;
            upload("mean_fit", kUnitMeanFit, meanFitImage(*package.mean_fit));
        }
        upload("index", kUnitIndex, package.index);
        upload("index_weight", kUnitIndexWeight, package.index_weight);
        upload("projection", kUnitProjection, package.projection);
    }
    if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
        char code[16];
        std::snprintf(code, sizeof(code), "0x%04X", unsigned(error));
        throw Error(std::string("package textures: GL error ") + code + " during upload");
    }
}

PackageTextures::~PackageTextures() {
    for (const TextureInfo& t : textures_) glDeleteTextures(1, &t.id);
}

void PackageTextures::upload(const std::string& name, int unit, const Image& image) {
    if (image.empty()) throw Error("package: part '" + name + "' is empty");
    static const GLenum kInternal[] = {GL_R32F, GL_RG32F, GL_RGB32F, GL_RGBA32F};
    static const GLenum kFormat[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
    if (image.channels < 1 || image.channels > 4)
        throw Error("package: part '" + name + "' has " + std::to_string(image.channels) +
                    " channels (1 to 4 upload)");
    TextureInfo t;
    t.name = name;
    t.unit = unit;
    t.width = image.width;
    t.height = image.height;
    t.channels = image.channels;
    const bool mipmapped = isColourUnit(unit);
    t.levels = mipmapped ? mipLevelCount(image.width, image.height) : 1;
    t.bytes = 0;
    for (int level = 0; level < t.levels; ++level)
        t.bytes += size_t(std::max(image.width >> level, 1)) *
                   size_t(std::max(image.height >> level, 1)) * size_t(image.channels) *
                   sizeof(float);
    glCreateTextures(GL_TEXTURE_2D, 1, &t.id);
    glTextureStorage2D(t.id, t.levels, kInternal[image.channels - 1], image.width, image.height);
    // Rows of 1-3 floats are not 4-byte multiples of anything but floats: alignment 4 is safe.
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTextureSubImage2D(t.id, 0, 0, 0, image.width, image.height, kFormat[image.channels - 1],
                        GL_FLOAT, image.data.data());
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
                      t.channels, "float", resolution.c_str(), t.levels, t.bytes);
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
                        {"format", "float"},
                        {"width", t.width},
                        {"height", t.height},
                        {"levels", t.levels},
                        {"bytes", t.bytes}});
        total += t.bytes;
    }
    return {{"textures", list}, {"total_bytes", total}};
}

}  // namespace btf
