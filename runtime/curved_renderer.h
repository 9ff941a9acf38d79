// The renderer for curved base surfaces (thesis 4.3, algorithm 5, 4.3.1; Chen & Chang 2008,
// "Normal-based curved silhouette rendering"): relief, BTF and mixed modes on a torus or a
// sphere, in world space (core/base_surface.h).
//
// The base's outer shell (the top of the volume, h = depth, pushed out by the tessellation's
// chord error so that the polygons enclose it) is rasterized with back faces culled; each
// fragment starts a ray at its texture coordinate (u, v) and height h_shell and marches it
// through tangent space with constant steps (shaders/curved_common.glsl): at every step the
// base frame (N, T, B = N x T, scaling factors s_u, s_v) is read from the texture-space maps
// (runtime/base_maps.h) at the current (u, v), and the world ray direction d becomes the
// texture-space step (T.d / s_u, B.d / s_v, N.d / k), k = BaseSurface::heightScale(), so the
// ray bends as the frame turns. A step that ends below the height field is refined by binary
// search (algorithm 5 interpolates linearly once); a ray that climbs out of the volume or runs
// out of steps is discarded. Shadow rays march the same way toward the light. Shading uses
// the relief map's normal carried to world space through the frame (the inverse transpose of
// the texture-to-world Jacobian) and shaders/lighting.glsl.
//
// BTF mode (4.3.1): the BTF of a tiled scene (no empty border) is looked up with the original
// texture coordinates, view and light carried into the volume's coordinates through a base
// frame: at the ray's entry into the volume (u, v, depth) as the thesis does, or at the relief
// hit (the default, CurvedOptions), lod from the distance to the entry and the world size of
// a tile there. Mixed mode blends the two as the flat renderer does (thesis 4.2).
//
// Light and camera are world-space (RenderSettings::light: unit, toward a directional light).
#pragma once

#include "core/base_surface.h"
#include "core/shared_glsl.h"
#include "runtime/base_maps.h"
#include "runtime/camera.h"
#include "runtime/gl_program.h"
#include "runtime/render_settings.h"
#include "runtime/textures.h"

#include <glad/gl.h>
#include <glm/glm.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace btf {

// Which tangent frame carries view and light into the BTF's directions (thesis 5.5, fig.
// 5.7): the base frame at the ray's entry (the thesis's choice: the BTF is looked up there)
// or the frame under the relief hit (the alternative the thesis discusses).
enum class BtfFrame { Entry, Hit };

// Which volume point the BTF is looked up at. Entry: the ray's entry (u, v, depth), "the
// original points on the surface volume" (thesis 4.2, 4.3.1). Hit: the relief hit (u, v, h)
// itself, through the rectifying projection of each BTF view (btf_common.glsl imagePoint):
// the BTF pixel whose flat ray reaches the point the bent ray reached. On a flat volume both
// give the same pixel of the nearest view (entry and hit lie on one straight ray); on a curved
// one the bent ray lands elsewhere than the flat ray from its entry would (thesis 5.5's first
// source of inconsistency), and Hit follows it. It costs the binary search in BTF mode.
enum class BtfPoint { Entry, Hit };

struct CurvedOptions {
    // The lookup at the hit (frame and point) brings the BTF closer to the curved relief than
    // the thesis's lookup at the entry, for one more binary search per pixel (the evaluation
    // report's curved section measures both).
    BtfFrame btf_frame = BtfFrame::Hit;
    BtfPoint btf_point = BtfPoint::Hit;
    // Scaling factors at the ray's height, s (1 + k_n k h), instead of the base's (the second
    // error source thesis 5.5 names for algorithm 5). false: algorithm 5 as published.
    bool scale_at_height = true;
    // BTF mode draws, instead of the BTF, the flat volume's relief mapping that an exact BTF
    // (uncompressed, unfiltered) would hold for the lookup (btf_frame, btf_point): the flat
    // ray along the lookup's view, shaded under its light. For measuring thesis 5.5's
    // curvature-induced inconsistency apart from the BTF's own approximation error.
    bool flat_reference = false;
    // Step length: at most this many relief texels along u or v per step, and at most
    // depth / height_steps along h, whichever is shorter (constant in texture space).
    float step_texels = 0.5f;
    int height_steps = 32;
};

// Uniform block `Curved` (binding kCurvedBlockBinding) of shaders/curved_common.glsl, std140.
struct alignas(16) CurvedUniforms {
    glm::vec4 base;      // repeat u, repeat v, height scale k, shell height (volume units)
    glm::vec4 march;     // step texels, height steps, 0, 0
    glm::ivec4 options;  // poles in v (sphere), BTF frame at the hit, scale at height, 0
};
static_assert(sizeof(CurvedUniforms) == 3 * 16, "std140 layout of the Curved block");

// The Curved block's binding (shaders/shared_constants.glsl).
using glsl::kCurvedBlockBinding;

// Shell tessellation: quads per tile and axis. 16 keeps the shell's outward margin (1.5 x the
// chord error) a small fraction of the volume's thickness on the bundled curved scenes, so
// rays cross little empty space before they reach h = depth (bench-gl_curved prints both).
inline constexpr int kShellSegmentsPerTile = 16;

class CurvedRenderer {
public:
    // `textures` (relief map, Ta / Td / Ts, and the BTF parts for BTF and mixed modes) must
    // outlive the renderer; requires a current GL 4.5 context. Renders the base maps and
    // uploads the shell; throws Error for a flat base or a GL error.
    CurvedRenderer(const PackageTextures& textures, const BaseSurface& base);
    ~CurvedRenderer();
    CurvedRenderer(const CurvedRenderer&) = delete;
    CurvedRenderer& operator=(const CurvedRenderer&) = delete;

    // Draws settings.mode into the bound framebuffer (viewport camera.width x camera.height,
    // camera in world space, outside the volume: rays enter through the shell's front faces):
    // RGB radiance, A = 1 where a ray meets the surface, depth of the hit. Throws Error for bad
    // settings; SurfaceRenderers::draw checks BTF / mixed modes against the package first.
    void draw(const Camera& camera, const RenderSettings& settings);

    CurvedOptions& options() { return options_; }
    const BaseSurface& base() const { return base_; }
    const BaseMaps& maps() const { return *maps_; }
    // The shell's outward margin (world units) and its height in volume units.
    float shellMargin() const { return shell_margin_; }
    float shellHeight() const { return shell_height_; }

private:
    const GlProgram& program(const std::vector<std::string>& defines);

    const PackageTextures& textures_;
    BaseSurface base_;
    CurvedOptions options_;
    std::unique_ptr<BaseMaps> maps_;
    std::unique_ptr<GlMesh> shell_;
    GLuint frame_buffer_ = 0, btf_buffer_ = 0, curved_buffer_ = 0;
    float shell_margin_ = 0.0f, shell_height_ = 0.0f;
    std::map<std::string, GlProgram> programs_;
};

}  // namespace btf
