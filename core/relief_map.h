// Relief map: the height field with its relaxed cone ratios and slopes, the one reconstruction
// of the surface that the synthesizer shades and the GL relief shader steps through, and a CPU
// reference of that shader's ray stepping.
//
// Relaxed cone stepping: Policarpo & Oliveira 2008, "Relaxed Cone Stepping for Relief
// Mapping", GPU Gems 3 ch. 18 (original cone ratios = thesis algorithm 1); corrected cone
// ratios after Ecke 2012, thesis section 3.1.2, algorithm 2 and fig. 3.3 / 3.4.
// Surface and shading normal: README, "Surface" (triangulation with the diagonal from
// cell corner (0,0) to (1,1), vertex normals from central differences, barycentric blend).
//
// Units used throughout:
// - (u, v): texture space, the unit square (period 1 when tiled).
// - height: the map's value in [0, 1], 1 = top of the volume ("height units").
// - volume height h = depth * height ("volume units", the same units as u and v).
// - cone ratio c: horizontal distance in (u, v) units per unit of height difference in height
//   units, so a cone with apex at height a holds the points at (u, v) distance <= c * (z - a)
//   for heights z >= a. In volume units the same cone has ratio c / depth. Stored in (0, 1].
#pragma once

#include "core/image.h"
#include "core/shared_glsl.h"

#include <glm/glm.hpp>

#include <array>
#include <optional>

namespace btf {

// Which relaxed cone ratios buildReliefMap computes.
enum class ConeAlgorithm {
    // Thesis algorithm 1 (Policarpo & Oliveira 2008): rays from the top of the source texel
    // through every other texel. Can skip features for rays shallower than those (thesis
    // fig. 3.4); O(texels^2), kept for comparison only.
    Original,
    // Thesis algorithm 2: a sample that is higher than the source and where the surface falls
    // away from the source (the height one sample further, or half a sample further, along
    // the direction from the source is lower) limits the cone to dist / (height difference).
    // The thesis searches square rings outwards while radius * spacing < (1 - height) *
    // ratio; buildReliefMap finds the same minimum with a pruned quadtree search. Safe for
    // rays of any elevation.
    Corrected,
};

// Channels of ReliefMap::texels.
inline constexpr int kReliefHeight = 0;  // height in [0, 1]
inline constexpr int kReliefCone = 1;    // relaxed cone ratio, see units above, in (0, 1]
inline constexpr int kReliefSlopeU = 2;  // sx = d(depth * height) / du (volume units per u)
inline constexpr int kReliefSlopeV = 3;  // sy = d(depth * height) / dv (volume units per v)
inline constexpr int kReliefChannels = 4;

// The triangle of the surface's triangulation that holds (u, v): its three corner texels and
// the barycentric weights of (u, v) in it. Any per-vertex quantity q is reconstructed as
// sum(weight[n] * q(texel[n])); this is the whole interpolation rule, written out so that the
// GLSL relief shader can reproduce it from three texelFetch calls.
struct SurfaceTriangle {
    std::array<glm::ivec2, 3> texel;  // (column, row) in ReliefMap::texels, row 0 = v = 1 edge
    glm::vec3 weight{0.0f};           // >= 0, sum 1
};

// The cell of the sample grid that holds (u, v): its four corner texels, corner (a, b) being
// a steps along u and b along v from corner (0, 0), and the local coordinates fu, fv in [0, 1].
struct SurfaceCell {
    glm::ivec2 c00{0}, c10{0}, c01{0}, c11{0};  // (column, row) in ReliefMap::texels
    float fu = 0.0f;
    float fv = 0.0f;
};

// Texel layout: texels is a width x height image with kReliefChannels channels; texel (i, j)
// is height sample (i, j), the same grid as the input height image: row 0 is the v = 1 edge,
// column 0 the u = 0 edge, like an image file. Non-tiled: sample (i, j) sits at
// u = i / (width - 1), v = 1 - j / (height - 1). Tiled: u = i / width, v = 1 - j / height, with
// period 1 (sample `width` is sample 0 again).
//
// Triangulation (README, "Surface"): cell (i, k), k the row counted from v = 0 (non-tiled
// k = height - 1 - j; tiled k = (height - j) mod height, since row 0 sits at v = 1 = 0), spans
// [u_i, u_i+1] x [v_k, v_k+1] with local fu, fv in [0, 1]; the diagonal runs from corner (0,0)
// to (1,1): fu >= fv -> triangle (0,0),(1,0),(1,1), fu < fv -> triangle (0,0),(0,1),(1,1).
struct ReliefMap {
    int width = 0;
    int height = 0;
    bool tiled = false;
    float depth = 0.0f;  // volume thickness relative to the side of the unit square
    Image texels;        // width x height x kReliefChannels, layout above

    // Distance in u (v) between neighbouring samples: 1 / (width - 1) or 1 / width when tiled.
    float spacingU() const { return glsl::reliefSpacingAxis(width, tiled); }
    float spacingV() const { return glsl::reliefSpacingAxis(height, tiled); }

    // The cell holding (u, v). Non-tiled: (u, v) is clamped into the unit square first (the
    // surface extends flat beyond its border; u = 1 lies in the last cell with fu = 1); tiled:
    // wrapped with period 1. A non-finite coordinate is taken as 0.
    SurfaceCell cellAt(float u, float v) const;
    // The triangle of that cell holding (u, v) (fu >= fv: the one below the diagonal).
    SurfaceTriangle triangleAt(float u, float v) const;
    // The corner texels of that cell with its local coordinates, as the relief shader reads
    // them (relief_cell.glsl).
    glsl::Cell cornersAt(float u, float v) const;

    // Height of the triangulated surface at (u, v), in [0, 1] (volume height = depth * this).
    float heightAt(float u, float v) const;

    // Shading normal at (u, v) in tangent space (x along u, y along v, z up; volume units):
    // the vertex normals normalize(-sx, -sy, 1) blended with the triangle's weights and
    // normalized. Unit length, z > 0.
    glm::vec3 normalAt(float u, float v) const;

    // Cone ratio traceRelief steps with at (u, v) for a ray running along the unit horizontal
    // `direction` (in (u, v)): the smallest of
    //  - the stored ratios of the 4 corners of the cell holding (u, v), and
    //  - 1 / rise, where rise is the steeper rise along `direction` of the cell's two
    //    triangles (height units per unit (u, v) distance), when it exceeds 1.
    // Why: the stored ratios are those of cones standing on the samples; a point inside a cell
    // sees its own cell's ridges and peaks from closer and in other directions than any corner
    // does, so a corner's cone can reach over a sliver of the cell's solid. Ahead of (u, v)
    // inside the cell the surface climbs at most `rise` per unit distance, so no point of the
    // cell ahead lies inside a cone of ratio 1 / rise on the surface below (u, v). Random-ray
    // tests against a linear search show the corner ratios alone miss such slivers on white
    // noise height fields (smooth fields are unaffected).
    float coneRatioAlong(float u, float v, const glm::vec2& direction) const;

    // Stored per-sample values, by column i and row j (row 0 = v = 1 edge).
    float sampleHeight(int i, int j) const { return texels.at(i, j, kReliefHeight); }
    float sampleConeRatio(int i, int j) const { return texels.at(i, j, kReliefCone); }
};

// Builds the relief map of a 1-channel height image (values in [0, 1], row 0 = v = 1 edge).
// Multithreaded (TBB). Throws Error when the image is not 1 channel, smaller than 2 x 2, or holds
// a value outside [0, 1] or a non-finite one, or when depth is not finite and > 0.
ReliefMap buildReliefMap(const Image& height, float depth, bool tiled,
                         ConeAlgorithm algorithm = ConeAlgorithm::Corrected);

// The relief map without its cone ratios (cone channel 0): the same heights and slopes as
// buildReliefMap, so heightAt and normalAt give the same bits, without the cone search that
// costs seconds at 512^2 samples. For shading only: never step through it (traceRelief).
// Throws Error when the image is not 1 channel or smaller than 2 x 2; heights are not checked.
// depth: finite (0 allowed: every normal is then +z).
ReliefMap buildReliefSurface(const Image& height, float depth, bool tiled);

// The cone ratio of one sample (column i, row j) computed by the plain algorithm, without the
// pruning buildReliefMap uses (for Corrected: every ring up to the thesis's loop bound, every
// texel on it). buildReliefMap must give the same values; tests check that it does. Same
// preconditions as buildReliefMap.
float referenceConeRatio(const Image& height, bool tiled, ConeAlgorithm algorithm, int i, int j);

// A ray's first intersection with the surface.
struct ReliefHit {
    glm::vec3 position{0.0f};  // (u, v, h) in volume units; (u, v) not wrapped when tiled
    float t = 0.0f;            // position = entry + t * direction
    int steps = 0;             // cone (or linear) steps taken before the binary search
};

// Smallest relaxed cone step of traceRelief: the shorter of kMinStepSamples sample spacings
// horizontally and kMinStepHeight height units vertically.
using glsl::kMinStepHeight;
using glsl::kMinStepSamples;

// CPU reference of the GL relief shader (thesis fig. 3.3; Policarpo & Oliveira 2008): from
// `entry` (u, v, h) in volume units, normally on the top face h = depth, along `direction`
// (u, v, h) in volume units (any length, pointing down: direction.z < 0), take up to
// `cone_steps` relaxed cone steps (each at least the minimum step above); at the first point
// at or below the surface, refine the last step with `binary_steps` halvings and return the
// middle of the final bracket. The surface height is sampled with heightAt, the cone ratio
// with coneRatioAlong. Each step goes to where the ray leaves the cone of ratio c standing on
// the surface below the ray: with gap = ray height - surface height (height units), run and
// fall the ray's horizontal and downward speed per unit t in (u, v) and height units,
// dt = c * gap / (run + c * fall).
// Returns nothing (a miss) when the ray does not descend (direction.z >= 0, or a fall of less
// than 1e-12 of its length, or a path to the bottom too long for a float), when entry or
// direction is not finite, when the ray leaves the unit square in (u, v) before meeting the
// surface (non-tiled), or when no step has reached the surface after cone_steps steps. Tiled
// maps wrap (u, v).
// Side walls (non-tiled) are the renderer's: a ray that entered through the top can only leave
// through a side above the border height (it would have met the surface first), so it never
// hits a wall here. The entry must lie in the unit square when non-tiled; an entry at or below
// the surface is returned as the hit with t = 0, which is how an entry on a side face below
// the border height (a wall hit, normal = that face's) comes back.
std::optional<ReliefHit> traceRelief(const ReliefMap& map, const glm::vec3& entry,
                                     const glm::vec3& direction, int cone_steps, int binary_steps);

// Dense linear search reference with the same conventions: `linear_steps` equal steps from the
// entry to where the ray leaves the volume (bottom h = 0, or the side of the unit square when
// non-tiled), then `binary_steps` halvings of the first step that ends at or below the surface.
// Features thinner than one step can be missed.
std::optional<ReliefHit> traceLinear(const ReliefMap& map, const glm::vec3& entry,
                                     const glm::vec3& direction, int linear_steps,
                                     int binary_steps);

}  // namespace btf
