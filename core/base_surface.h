// Curved base surfaces (thesis section 4.3): the torus and the sphere the height field is laid
// on, as a parametric map from texture space to world space, with the tangent frame and the
// tangent / bi-tangent scaling factors of thesis fig. 4.4 at every point.
//
// The displaced surface displaced(uv, depth * height(uv)), height(uv) being the relief map's
// tiled surface (core/relief_map.h heightAt), IS the curved surface: the GL curved relief
// renderer (thesis algorithm 5, after Chen & Chang 2008, "Normal-based curved silhouette
// rendering") approximates it by bending rays in tangent space with the normal and tangent
// maps made from frame(); the Embree ground truth (synth/curved_trace.h) triangulates it.
//
// World space: right-handed, z up, the surface centred at the origin (torus axis = z).
// Texture space: u in [0, repeat.x), v in [0, repeat.y); one tile of the height field is the
// unit square, so the field repeats repeat.x times along u and repeat.y times along v.
//
// Shapes (scene key "base", parameters "base.params", defaults in brackets):
//   plane   the unit tile itself, P = (u - 1/2, v - 1/2, 0): the flat volume of the README's "Surface"
//           (no parameters; repeat is 1 x 1, heightScale 1).
//   torus   "major_radius" R [1.0], "minor_radius" r [0.4] (0 < r < R), "repeat" [[8, 3]]:
//           u runs around the big circle (toroidal angle 2 pi u / repeat.x from +x towards
//           +y), v around the tube (poloidal angle 2 pi v / repeat.y, 0 on the outer
//           equator, rising towards +z):
//             P = ((R + r cos b) cos a, (R + r cos b) sin a, r sin b).
//   sphere  "radius" R [1.0], "repeat" [[8, 4]]: u runs around the z axis (longitude
//           2 pi u / repeat.x), v from the south pole (v = 0) to the north pole
//           (v = repeat.y) (latitude pi v / repeat.y - pi / 2).
// "repeat" is [integer >= 1, integer >= 1]: whole tiles, so the height field joins itself at
// the seams (thesis 4.3.1). Curved shapes therefore need a tiled scene ("tiled": true).
//
// Height: a volume height h (= depth * height, in tile units, README, "Surface")
// lifts the point by heightScale() * h along the normal. heightScale is the side of a square
// tile of the mean tile area (sqrt(area / tiles)), so depth keeps its flat meaning
// "thickness relative to the tile's side" on average; where the map stretches (the torus's
// outer equator, the sphere's equator versus its poles) the relief is relatively flatter or
// steeper, as for any texture on a non-uniform parametrization.
#pragma once

#include "core/scene.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace btf {

struct PackageInfo;

// The base surface's local frame at one (u, v).
struct BaseFrame {
    glm::vec3 position{0.0f};   // world point of the base surface at (u, v)
    glm::vec3 normal{0.0f};     // unit, outward
    glm::vec3 tangent{0.0f};    // unit, along +u
    glm::vec3 bitangent{0.0f};  // unit, normal x tangent (along +v: the maps here are orthogonal)
    glm::vec2 scale{0.0f};      // |dP/du|, |dP/dv|: world length per unit of u and v (fig. 4.4)
};

// A triangle mesh of the base, for the GL side (texture-space normal and tangent maps, the
// rasterized shell) and for tests. u and v are unwrapped: the vertices on the seams u =
// repeat.x and v = repeat.y are duplicates of those at 0 with their own texture coordinates.
struct BaseMesh {
    std::vector<glm::vec3> positions, normals, tangents;  // per vertex; normals, tangents unit
    std::vector<glm::vec2> uvs;                           // texture coordinates (tile units)
    std::vector<uint32_t> indices;  // triangles, counter-clockwise seen from outside
};

class BaseSurface {
public:
    // The base of `scene` (scene.base, scene.base_params). Throws Error with one line naming
    // the key on an unknown parameter, a wrong type or range, or a curved shape in a scene
    // that is not tiled.
    static BaseSurface fromScene(const Scene& scene);
    // The base a package header records (btf:base_shape, btf:base_params, btf:tiled).
    static BaseSurface fromPackage(const PackageInfo& info);
    // The same from the parts; `tiled` is the scene's "tiled".
    static BaseSurface make(BaseShape shape, const nlohmann::json& params, bool tiled);

    BaseShape shape() const { return shape_; }
    bool curved() const { return shape_ != BaseShape::Plane; }
    // u in [0, repeat.x), v in [0, repeat.y); one tile = the unit square.
    glm::vec2 repeat() const { return repeat_; }

    // Frame at (u, v). Torus: periodic in u and v with the periods of repeat(); sphere:
    // periodic in u, v clamped to [0, repeat.y] (the poles); plane: affine in (u, v), the
    // unit tile extended flat. A non-finite coordinate is taken as 0. Finite everywhere. At
    // the sphere's poles dP/du vanishes: there the frame is the limit of the frames along the
    // meridian u (tangent = the direction of +u just off the pole,
    // bitangent = normal x tangent) and scale.x = 0.
    BaseFrame frame(glm::vec2 uv) const;

    // Normal curvatures along +u and +v at (u, v) (1 / world units, positive where the
    // surface bends away from its normal, as a sphere does): dN/du = k.x * dP/du and
    // dN/dv = k.y * dP/dv, since u and v follow the lines of curvature here. So the surface
    // lifted by a world distance w along N has scaling factors scale * (1 + k * w).
    // Torus: (cos b / (R + r cos b), 1 / r); sphere: (1 / R, 1 / R); plane: 0.
    glm::vec2 curvature(glm::vec2 uv) const;

    // World units per unit of volume height h (h = depth * height); see the header comment.
    float heightScale() const { return height_scale_; }

    // frame(uv).position + heightScale() * h * frame(uv).normal.
    glm::vec3 displaced(glm::vec2 uv, float h) const;

    // segments_u x segments_v quads over the whole texture range (not per tile), two
    // triangles each with the diagonal from the quad's (0, 0) to its (1, 1) corner, vertex
    // frames from frame(). Throws Error unless both counts are in [1, 65536]. On the sphere
    // the pole rows hold one vertex per column (all at the pole, each with its own u) so that
    // the texture-space image of the mesh is the full rectangle; their triangles with two
    // corners on the pole have zero area in world space.
    BaseMesh tessellate(int segments_u, int segments_v) const;

    // Centre of the surface (the origin for every shape).
    glm::vec3 center() const { return glm::vec3(0.0f); }
    // Radius around center() of a sphere holding the displaced surface for heights
    // 0 <= h <= max_h (volume units).
    float boundingRadius(float max_h) const;

    // The effective base.params, every default filled in (for Scene::json).
    const nlohmann::json& params() const { return params_; }

    // Shape parameters (0 where the shape has none).
    float majorRadius() const { return major_radius_; }  // torus R, sphere radius
    float minorRadius() const { return minor_radius_; }  // torus r (0 otherwise)

private:
    BaseShape shape_ = BaseShape::Plane;
    glm::vec2 repeat_{1.0f};
    float major_radius_ = 0.0f;
    float minor_radius_ = 0.0f;
    float height_scale_ = 1.0f;
    nlohmann::json params_ = nlohmann::json::object();
};

}  // namespace btf
