// Every part of a package uploaded to the GPU (core/package.h): one 2D texture per part, same
// size, the package's values, bound to fixed texture units. The GPU formats follow the
// package's storage (README, "Package file"): float storage uploads 32-bit float, compact
// storage half eigen and weight maps, a unorm16 relief map and the colour maps as stored
// (srgb8, half or float); either way the relief texture holds height and cone ratio only (the
// shaders derive the slopes from the heights) and the index map 8-bit direction indices.
//
// Row rule (the one rule of the runtime): file row y is GL texel row y. Shaders address
// texels with texelFetch(ivec2(x, y)) using the package's own (x, y) from core/package.h,
// so a texel's row 0 is the file's row 0 (the v = 1 edge for images and textures), even
// though GL would call it the bottom row. Where a shader turns (u, v) into a row it writes
// the conversion out (shaders/relief_common.glsl: j = H - 1 - k for the relief map's grid
// row k, Texture::sample's rows for Ta / Td / Ts; btf_common.glsl: image row = (1 - y) R).
// No texture is ever sampled with normalized coordinates except the weight map under
// WeightFilter::Linear, whose coordinates are clamped half a texel inside each level tile
// (the package's tiles lie side by side; linear filtering would blend a neighbour in), and
// Ta / Td / Ts under TextureFilter::Mipmap (relief_common.glsl sampleColour): those three
// carry a full mip chain (level 0 = the package's texels, so texelFetch reads them as
// before), trilinear filtering, and wrap when the surface is tiled (clamp otherwise).
//
// GPU memory: each texture's size is width x height x channels x the bytes per channel of
// its format, summed over its mip levels (about 4/3 of level 0 for Ta / Td / Ts, 1 level for
// every other part). A driver may pad RGB to RGBA internally; the figures are what we ask for.
#pragma once

#include "core/package.h"

#include <glad/gl.h>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace btf {

// Texture units (binding points). The shaders receive them as #defines TEX_RELIEF ... (see
// textureUnitDefines), so the numbers live only here.
enum TextureUnit : int {
    kUnitRelief = 0,
    kUnitAmbient,
    kUnitDiffuse,
    kUnitSpecular,
    kUnitEigen,
    kUnitWeight,
    kUnitMean,
    kUnitMeanFit,
    kUnitIndex,
    kUnitIndexWeight,
    kUnitProjection,
    kUnitCount
};

// "TEX_RELIEF 0", ... for GlProgram's defines.
std::vector<std::string> textureUnitDefines();

// How one part is stored on the GPU: sized internal format, the client data's type, the
// bytes per channel asked for and the name textureTable prints.
struct GlStorage {
    GLenum internal;
    GLenum type;
    size_t channel_bytes;
    const char* name;
};

struct TextureInfo {
    std::string name;    // the package part's name (core/package.h)
    std::string format;  // float, half, unorm16, unorm8 or srgb8
    int unit = -1;
    GLuint id = 0;
    int width = 0, height = 0, channels = 0;  // of level 0
    int levels = 1;                           // mip levels (Ta / Td / Ts: down to 1 x 1)
    size_t bytes = 0;  // sum over the levels of width * height * channels * bytes per channel
};

class PackageTextures {
public:
    // Uploads every non-empty part of `package` (requires a current GL 4.5 context, which
    // must outlive this object). A package without BTF parts (surfacePackage in
    // runtime/headless.h) is fine for relief rendering: hasBtf() is then false. Throws Error
    // if a part's channel count is not 1..4 or the upload raises a GL error.
    explicit PackageTextures(const Package& package);
    ~PackageTextures();
    PackageTextures(const PackageTextures&) = delete;
    PackageTextures& operator=(const PackageTextures&) = delete;

    // Binds every texture to its unit.
    void bind() const;

    const std::vector<TextureInfo>& textures() const { return textures_; }
    size_t totalBytes() const;
    const PackageInfo& info() const { return info_; }
    const PackageLayout& layout() const { return layout_; }
    bool hasBtf() const { return has_btf_; }
    bool hasMeanFit() const { return has_mean_fit_; }
    // Relief-map height range (height units, [0, 1]) and size.
    float minHeight() const { return min_height_; }
    float maxHeight() const { return max_height_; }
    int reliefWidth() const { return relief_width_; }
    int reliefHeight() const { return relief_height_; }

private:
    void upload(const std::string& name, int unit, const Image& image, const GlStorage& storage,
                int channels);
    void uploadStored(const std::string& name, int unit, const StoredTexels& texels,
                      const GlStorage& storage);
    void create(const std::string& name, int unit, int width, int height, int channels,
                const GlStorage& storage, const void* data);
    void floatRelief(const Image& relief);
    void storedRelief(const StoredTexels& relief);
    void uploadBtf(const Package& package);

    std::vector<TextureInfo> textures_;
    PackageInfo info_;
    PackageLayout layout_;
    bool has_btf_ = false;
    bool has_mean_fit_ = false;
    float min_height_ = 0.0f, max_height_ = 0.0f;
    int relief_width_ = 0, relief_height_ = 0;
};

// Table 5.3 of the thesis (texture, channels, format, resolution, mip levels, bytes, total) as
// text, and as JSON ({"textures": [{name, channels, width, height, levels, bytes}...],
// "total_bytes": N}).
std::string textureTable(const std::vector<TextureInfo>& textures);
nlohmann::json textureJson(const std::vector<TextureInfo>& textures);

}  // namespace btf
