// Relief renderer (thesis 3.1.2 and 4.2; Policarpo & Oliveira 2008): per-pixel relaxed cone
// stepping + binary search through the package's relief map, a shadow ray toward the light and
// shading with shaders/lighting.glsl, on the same triangulated surface and normals the
// synthesizer ray traces (README "How it works", Surface). Pixels whose ray misses the
// surface are left untouched (discarded), so silhouettes and the coverage of a rectified
// image follow the surface. Shaders: relief.vert + relief.frag (relief_common.glsl).
#pragma once

#include "runtime/camera.h"
#include "runtime/render_settings.h"
#include "runtime/surface_pass.h"
#include "runtime/textures.h"

namespace btf {

class ReliefRenderer {
public:
    // Compiles the program (Error naming file:line on a compile error). `textures` must
    // outlive the renderer; requires a current GL 4.5 context.
    explicit ReliefRenderer(const PackageTextures& textures);

    // Draws into the bound framebuffer (viewport camera.width x camera.height): RGB radiance,
    // A = 1 where the surface is hit; depth = the hit's window depth. settings.mode and
    // interpolation are ignored.
    void draw(const Camera& camera, const RenderSettings& settings);

private:
    const PackageTextures& textures_;
    SurfacePass pass_;
};

}  // namespace btf
