// BTF renderer (thesis 4.1, algorithms 3 and 4) and the mixed relief/BTF renderer (4.2), on
// shaders/btf.frag + btf_common.glsl. Per pixel: the relief stepping decides the silhouette;
// at the ray's entry into the volume the BTF is decompressed for the view and light
// directions (nearest, mean-only, full 9-tap or fitted-mean interpolation), using pyramid
// levels floor(lod)..L-1 with lod = log2(distance) + bias (thesis eq. 4.2), the finest one
// faded by 1 - fract(lod); mixed mode blends in the relief renderer for lod < 0.
#pragma once

#include "runtime/camera.h"
#include "runtime/render_settings.h"
#include "runtime/surface_pass.h"
#include "runtime/textures.h"

#include <glm/glm.hpp>

namespace btf {

// The length of the Btf block's level_tile (shaders/shared_constants.glsl).
using glsl::kMaxBtfLevels;

// Uniform block `Btf` (binding kBtfBlockBinding) of shaders/btf_common.glsl, std140.
struct alignas(16) BtfUniforms {
    glm::ivec4 shape;                      // levels L, groups G, resolution R, 0
    glm::ivec4 first_group;                // Y, Cb, Cr, 0
    glm::ivec4 group_count;                // Y, Cb, Cr, 0
    glm::ivec4 level_tile[kMaxBtfLevels];  // weight tile (k, 0) origin x, y; size s_k; 0
    glsl::DirectionRings directions;       // the package's direction set (directions.glsl)
};
static_assert(sizeof(BtfUniforms) == 3 * 16 + kMaxBtfLevels * 16 + (kMaxDirectionRings + 1) * 16,
              "std140 layout of Btf");

// The block for `textures`' package: pyramid shape, channel groups, each level's weight
// tile and the direction set. Shared by the flat and the curved BTF renderers. Throws Error naming `who` for more
// than kMaxBtfLevels levels.
BtfUniforms btfUniforms(const PackageTextures& textures, const char* who);

class BtfRenderer {
public:
    // `textures` must hold the BTF parts (hasBtf) and outlive the renderer; requires a current
    // GL 4.5 context. Throws Error otherwise, or for more than kMaxBtfLevels levels.
    explicit BtfRenderer(const PackageTextures& textures);
    ~BtfRenderer();
    BtfRenderer(const BtfRenderer&) = delete;
    BtfRenderer& operator=(const BtfRenderer&) = delete;

    // Draws settings.mode Btf or Mixed into the bound framebuffer, like ReliefRenderer::draw.
    // Compiles the program of a mode/interpolation pair on first use. Throws Error for
    // RenderMode::Relief; SurfaceRenderers::draw checks the interpolation against the package.
    void draw(const Camera& camera, const RenderSettings& settings);

private:
    const PackageTextures& textures_;
    SurfacePass pass_;
    GLuint btf_buffer_ = 0;
};

}  // namespace btf
