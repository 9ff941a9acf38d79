// The rectifying projection (thesis 3.2, eq. 3.6-3.9; README, "Rectified images").
//
// A volume point (u, v, h), h = height * depth, seen from view (theta, phi) maps to image
// coordinates (x, y) in [0, 1]^2:
//     x = sx * (u - tx * h) + ox,    y = sy * (v - ty * h) + oy,
// with tx = tan(theta) cos(phi), ty = tan(theta) sin(phi) (projection onto the base plane
// along the view direction) and (sx, ox, sy, oy) mapping the bounding box of the projected
// volume onto [0, 1]^2. Image x follows u, image y follows v; y = 1 is the image's top row
// (row 0). These six numbers are what the runtime's projection map stores per view.
#pragma once

#include "core/shared_glsl.h"

#include <glm/glm.hpp>

#include <array>

namespace btf {

struct RectifyingProjection {
    float sx = 1, sy = 1;  // scale
    float tx = 0, ty = 0;  // shear by height
    float ox = 0, oy = 0;  // offset

    // Volume point (u, v, h) -> image point (x, y), as the BTF shaders' imagePoint
    // (projection.glsl).
    glm::vec2 apply(const glm::vec3& uvh) const {
        return glsl::projectToImage({sx, sy}, {tx, ty}, {ox, oy}, uvh);
    }
    // The point at height h whose projection is (x, y).
    glm::vec3 unproject(const glm::vec2& xy, float h) const {
        return {(xy.x - ox) / sx + tx * h, (xy.y - oy) / sy + ty * h, h};
    }
    // The 6 parameters in the projection map's order: sx, sy, tx, ty, ox, oy.
    std::array<float, 6> parameters() const { return {sx, sy, tx, ty, ox, oy}; }
    static RectifyingProjection fromParameters(const std::array<float, 6>& p);
};

// The projection for view (theta, phi), radians, theta in [0, pi/2), and volume depth.
// Grazing views (theta near 90 degrees) stay finite: tan(theta) is clamped so that the
// shear stays representable (documented in the implementation).
RectifyingProjection rectifyingProjection(float theta, float phi, float depth);

// Tiled surfaces (thesis 4.3.1, "only render the top surface of the surface volume directly
// to a square texture"): the image is one period of the surface seen through the top of the
// volume, sx = sy = 1 and the top h = depth mapped to itself, (x, y) = (u, v). A tiled field
// repeats with period 1, so every view's image is exactly periodic with period R pixels (no
// border to fill, a 2 x 2 box pyramid stays periodic while its sides are even) and a volume
// point's image point modulo 1 is a texel of every image, whatever the view; the runtime
// looks the BTF up with the original texture coordinates of the entry point. Same shear and
// grazing clamp as rectifyingProjection.
RectifyingProjection tiledProjection(float theta, float phi, float depth);

// The projection a scene's BTF images use: tiledProjection for a tiled surface, else
// rectifyingProjection (the projected volume's bounding box; README, "Rectified images").
RectifyingProjection viewProjection(float theta, float phi, float depth, bool tiled);

// The thesis's eq. 3.9 homogeneous 4 x 4 matrix (row vector times matrix, as printed) for
// 0 <= phi <= pi/2, for the test that checks our form against it.
std::array<std::array<float, 4>, 4> thesisProjectionMatrix(float theta, float phi, float depth);

}  // namespace btf
