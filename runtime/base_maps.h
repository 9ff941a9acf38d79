// The normal and tangent maps of a curved base surface (thesis 4.3, fig. 4.4; Chen & Chang
// 2008, "Normal-based curved silhouette rendering"), rendered in texture space: the base
// mesh is drawn with its texture coordinates as positions into float textures, so that
// every texel holds the frame of the base point with that (u, v):
//   normal map     RGB outward unit normal N, A tangent scaling factor s_u = |dP/du|
//   tangent map    RGB unit tangent T (along +u), A bi-tangent scaling factor s_v = |dP/dv|
//   curvature map  R k_u = (dN/du . T) / s_u, G k_v = (dN/dv . B) / s_v (normal curvatures
//                  along u and v, 1 / world units), for the scaling factors at height h:
//                  |d/du (P + k h N)| = s_u (1 + k_u k h) on the principal-aligned maps of
//                  core/base_surface.h (the correction thesis 5.5 says algorithm 5 lacks).
// The bi-tangent is N x T, as in algorithm 5 line 5. World units throughout; the scaling
// factors are world length per unit of texture coordinate.
//
// Layout: the maps cover the whole texture range [0, repeat.x) x [0, repeat.y) with
// kBaseMapTexelsPerTile texels per tile and axis (a torus's tiles are congruent but rotated,
// so one texel set per tile would need the rotation too; at 32 x 32 texels per tile the
// whole range costs 3 x 16 bytes per texel, 1.2 MB for the default torus). Texel (i, j)'s
// centre is (u, v) = ((i + 0.5) / W repeat.x, (j + 0.5) / H repeat.y), GL row j = v (the
// maps are GL's own, never files). The shader reads them with normalized coordinates uv /
// repeat and bilinear filtering, wrapping in u (and in v on the torus; the sphere's v is
// clamped at the poles).
//
// The scaling factors and curvatures are the vertices' exact values from BaseSurface::frame
// and ::curvature (for an arbitrary mesh they would come from each triangle's Jacobian and
// the change of the vertex normals across it); the GPU
// interpolates them over the triangles like the normal and tangent.
#pragma once

#include "core/base_surface.h"
#include "core/package.h"
#include "runtime/textures.h"

#include <glad/gl.h>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

namespace btf {

// Texture units of the maps, after the package's own (runtime/textures.h).
inline constexpr int kUnitBaseNormal = kUnitCount;
inline constexpr int kUnitBaseTangent = kUnitCount + 1;
inline constexpr int kUnitBaseCurvature = kUnitCount + 2;

// Texels per tile and axis of the maps. The frame turns by at most 2 pi / (repeat * 32) per
// texel (120 degrees per tile around the default torus's tube: 3.75 degrees per texel), where
// bilinear interpolation of unit vectors, normalized, is off by about 1e-3 degree.
inline constexpr int kBaseMapTexelsPerTile = 32;

// "TEX_BASE_NORMAL 11", ... for GlProgram's defines.
std::vector<std::string> baseMapUnitDefines();

// The curved base a package records (btf:base_shape, btf:base_params), or nullopt for the
// plane. readPackage has validated it; a PackageInfo built in code may still throw Error
// naming the key for bad parameters.
std::optional<BaseSurface> packageBase(const PackageInfo& info);

// One attribute of an interleaved float vertex; attribute n is read at shader location n.
struct VertexAttribute {
    GLint components;
    GLuint offset;  // bytes from the vertex's start
};

// A triangle mesh on the GPU: the interleaved vertices, the indices and the vertex array that
// reads them (the base maps' texture-space mesh, the curved renderer's shell). Owns its GL
// objects; requires a current GL 4.5 context for its life.
class GlMesh {
public:
    template <typename Vertex>
    GlMesh(const std::vector<Vertex>& vertices, const std::vector<uint32_t>& indices,
           std::initializer_list<VertexAttribute> attributes)
        : GlMesh(vertices.data(), vertices.size() * sizeof(Vertex), GLsizei(sizeof(Vertex)),
                 indices, attributes) {}
    GlMesh(const void* vertices, size_t bytes, GLsizei stride, const std::vector<uint32_t>& indices,
           std::initializer_list<VertexAttribute> attributes);
    ~GlMesh();
    GlMesh(const GlMesh&) = delete;
    GlMesh& operator=(const GlMesh&) = delete;

    // Draws the triangles with the program and state bound.
    void draw() const;

private:
    GLuint vao_ = 0, vertex_buffer_ = 0, index_buffer_ = 0;
    GLsizei index_count_ = 0;
};

class BaseMaps {
public:
    // Renders the maps of `base` (curved). Requires a current GL 4.5 context for the object's
    // life. Throws Error for a flat base or a GL error.
    explicit BaseMaps(const BaseSurface& base, int texels_per_tile = kBaseMapTexelsPerTile);
    ~BaseMaps();
    BaseMaps(const BaseMaps&) = delete;
    BaseMaps& operator=(const BaseMaps&) = delete;

    // Binds the three maps to kUnitBaseNormal, kUnitBaseTangent, kUnitBaseCurvature.
    void bind() const;

    int width() const { return width_; }
    int height() const { return height_; }
    size_t bytes() const { return size_t(width_) * size_t(height_) * 3 * 4 * sizeof(float); }

    // The maps read back (RGBA, GL row 0 = v near 0), for tests: 0 normal, 1 tangent,
    // 2 curvature.
    std::vector<float> read(int map) const;

private:
    int width_ = 0, height_ = 0;
    GLuint textures_[3] = {0, 0, 0};
};

}  // namespace btf
