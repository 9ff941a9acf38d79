// Ground truth for curved base surfaces: the base displaced by the height field,
// triangulated and ray traced with Embree, seen through a perspective camera under a
// world-space directional light. btf-check compares the GL curved relief renderer (thesis
// algorithm 5, runtime/curved_renderer.h) with it, so the check measures the bent rays'
// silhouette and shading error rather than describing it.
//
// The surface (core/base_surface.h): D(u, v) = base.displaced((u, v), depth * height(u, v)),
// height the relief map's tiled surface. The mesh holds one vertex per height sample and tile,
// at texture coordinates (I / W, K / H) for a W x H height map, I in [0, W repeat.x),
// K in [0, H repeat.y) (the sphere adds the north pole row K = H repeat.y; its pole rows hold
// one vertex per column, all on the axis), and two triangles per cell with the diagonal from
// the cell's corner (0, 0) to (1, 1), as the flat mesh (README, "Surface"). Within a
// triangle the texture coordinates are the barycentric blend of its corners' (never wrapped
// across a seam), so a hit's (u, v) and the flat surface's agree texel for texel.
//
// Shading normal: the GL renderer's, made per vertex and blended over the triangle. At a
// vertex with base frame (T, B, N), scaling factors s and normal curvatures kappa, the
// displaced surface's tangents are dD/du = s_u (1 + kappa_u w) T + k h_u N and
// dD/dv = s_v (1 + kappa_v w) B + k h_v N (k = heightScale, w = k h the vertex's lift,
// h_u, h_v the relief map's central-difference slopes), so its normal is
//     n = normalize(-k h_u / s'_u T - k h_v / s'_v B + N),  s' = s (1 + kappa w),
// the relief map's normal (-h_u, -h_v, 1) carried to world space through the inverse
// transpose of the texture-to-world Jacobian (J = [s'_u T, s'_v B, k N]), which is what the
// curved renderer computes with scaling factors taken at the ray's height. The scaling factors
// are floored at 1e-6 k (the sphere's poles, where s_u = 0, as the GL frame's floor).
// Geometric normal: the hit triangle's face normal (outward: triangles wind counter-clockwise
// seen from outside).
//
// Radiance per sample (thesis eq. 3.5, shaders/lighting.glsl via core/lighting.h, the same
// Ta / Td / Ts bilinear lookups as core/scene.h Texture::sample with tiling):
//     L = Ta + E0 * V(l) * (f_d + f_s) max(n.l, 0).
// V(l) = 1 without shadows; with shadows 0 when l lies behind the hit triangle's plane, else
// a shadow ray from the hit (lifted along the base normal N) toward l:
//  - ShadowReach::Volume (default): only the relief volume can shadow: the ray is tested up
//    to where it leaves the volume's top shell D(u, v) = displaced(uv, depth) (triangulated on
//    the same grid). This is what the curved relief renderer's shadow rays compute (thesis
//    4.3 traces them in tangent space until they leave the volume), so the check compares
//    like with like.
//  - ShadowReach::Object: the whole closed surface can shadow (one side of the torus on the
//    other), the physically complete answer.
// Pixels: spp = k x k pixel-centred samples (sample (a, b) at ((a + 0.5) / k, (b + 0.5) / k)
// of the pixel); radiance = the mean over the samples that hit, A = coverage = the fraction
// that hit (0 and RGB 0 where none did), as synth/trace.h.
//
// Thread-safe after construction; render() is multithreaded (TBB) and deterministic.
#pragma once

#include "core/base_surface.h"
#include "core/image.h"
#include "core/relief_map.h"
#include "core/scene.h"

#include <embree3/rtcore.h>
#include <glm/glm.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace btf {

// A pinhole (or any projective) camera: clip -> world with OpenGL conventions (NDC in
// [-1, 1]^3, z = -1 the near plane). Pixel (col, row) of a width x height image, row 0 the
// top, is NDC x = 2 (col + fx) / width - 1, y = 1 - 2 (row + fy) / height; its ray runs from
// the NDC point at z = -1 to the one at z = 1 (near and far plane clipping as in GL).
struct CurvedCamera {
    glm::vec3 eye{0.0f};  // for the record (the rays come from inv_view_proj)
    glm::mat4 inv_view_proj{1.0f};
    int width = 1, height = 1;
};

enum class ShadowReach { Volume, Object };

struct CurvedTraceOptions {
    int samples_per_axis = 1;  // k: k x k samples per pixel, in [1, 16]
    ShadowReach shadow_reach = ShadowReach::Volume;
};

// One ray's first meeting with the displaced surface.
struct CurvedHit {
    float t = 0.0f;            // distance along the (unit) ray direction
    glm::vec3 position{0.0f};  // world
    glm::vec2 uv{0.0f};        // texture coordinates (tile units, in the base's range)
    float h = 0.0f;            // volume height at the hit (depth * height)
    glm::vec3 ns{0.0f};        // shading normal (world, unit)
    glm::vec3 ng{0.0f};        // geometric normal (world, unit, outward)
    bool back_face = false;    // met from inside the solid (a crack; shaded with -ng, unlit)
};

class CurvedTracer {
public:
    // Builds the displaced mesh and the volume's top shell of `scene` (base torus or sphere,
    // tiled; height map at least 2 x 2). Throws Error for a flat base, a bad scene or an
    // Embree failure. Interreflection is not simulated (scene.bounces is ignored; btf-check
    // turns it off on both sides).
    explicit CurvedTracer(const Scene& scene);
    ~CurvedTracer();
    CurvedTracer(const CurvedTracer&) = delete;
    CurvedTracer& operator=(const CurvedTracer&) = delete;

    // RGBA image (row 0 = top): RGB radiance, A = coverage. `light`: world-space direction
    // toward the directional light (any non-zero length; normalized here). Throws Error for
    // a bad camera size, sample count or light.
    Image render(const CurvedCamera& camera, const glm::vec3& light,
                 const CurvedTraceOptions& options = {}) const;

    // The first hit of origin + t direction (direction unit) with t in [tnear, tfar].
    std::optional<CurvedHit> intersect(const glm::vec3& origin, const glm::vec3& direction,
                                       float tnear, float tfar) const;
    // Radiance of a hit toward `wo` (unit, toward the viewer) under the unit `light`.
    glm::vec3 radiance(const CurvedHit& hit, const glm::vec3& wo, const glm::vec3& light,
                       ShadowReach reach) const;
    // V(l) of the header comment for a hit (1 without shadows in the scene).
    float visibility(const CurvedHit& hit, const glm::vec3& light, ShadowReach reach) const;

    const BaseSurface& base() const { return base_; }
    size_t triangleCount() const { return indices_.size() / 3; }
    size_t vertexCount() const { return positions_.size(); }
    // Largest volume height of the field (depth * max height).
    float maxHeight() const { return max_h_; }

private:
    glm::ivec2 cellOf(uint32_t primitive, int* triangle) const;
    // The constructor's steps (the grid sizes set first): vertices, then the triangles.
    std::vector<glm::vec3> buildVertices();
    void buildIndices();

    Scene scene_;
    BaseSurface base_;
    ReliefMap slopes_;                   // heights and slopes, no cone ratios (buildReliefSurface)
    int samples_u_ = 0, samples_v_ = 0;  // height map W x H
    int columns_ = 0, rows_ = 0;         // vertex grid; cells: columns_ x cell_rows_
    int cell_rows_ = 0;
    float max_h_ = 0.0f;
    float ray_offset_ = 0.0f;                     // lift of shadow-ray origins (world)
    std::vector<glm::vec3> positions_, normals_;  // per vertex (world)
    std::vector<float> heights_;                  // per vertex volume height
    std::vector<uint32_t> indices_;
    RTCScene surface_ = nullptr;
    RTCScene shell_ = nullptr;
};

}  // namespace btf
