// The thesis's 81-direction set (table 3.2a) and lookups into it (thesis 4.1.1, 4.1.4).
//
// theta = 0, 17, 34, 51, 68, 85 degrees with 1, 6, 12, 18, 20, 24 phi steps, indexed
// theta-major with phi ascending from 0 (README, "Directions"). Used for views and lights alike.
#pragma once

#include "core/image.h"

#include <glm/glm.hpp>

#include <array>

// The rings as the shaders have them (the rest of the shared code: core/shared_glsl.h).
namespace btf::glsl {
#include "shaders/directions.glsl"
}  // namespace btf::glsl

namespace btf {

using glsl::kDirectionCount;
inline constexpr int kThetaRingCount = glsl::kRingCount;
inline constexpr std::array<float, kThetaRingCount> kRingThetaDegrees{
    0.0f * glsl::kRingThetaStepDegrees, 1.0f * glsl::kRingThetaStepDegrees,
    2.0f * glsl::kRingThetaStepDegrees, 3.0f * glsl::kRingThetaStepDegrees,
    4.0f * glsl::kRingThetaStepDegrees, 5.0f * glsl::kRingThetaStepDegrees};
inline constexpr std::array<int, kThetaRingCount> kRingPhiCount{
    glsl::ringPhiCount(0), glsl::ringPhiCount(1), glsl::ringPhiCount(2),
    glsl::ringPhiCount(3), glsl::ringPhiCount(4), glsl::ringPhiCount(5)};
static_assert(kThetaRingCount == 6 && glsl::ringStart(kThetaRingCount) == kDirectionCount,
              "the rings hold the direction set");

struct Direction {
    float theta;  // radians from the normal
    float phi;    // radians from +x towards +y, in [0, 2 pi)
    glm::vec3 vector() const;
};

// Direction `index` in [0, 81).
Direction direction(int index);
// All 81, in index order.
const std::array<Direction, kDirectionCount>& directions();

// Index of the direction closest (largest dot product) to (theta, phi), radians. theta is
// clamped to [0, pi/2]; phi may be any value (wraps). The shaders' (directions.glsl), whose
// ring points are float ones: they can differ from direction(i).vector() in the last bit.
int nearestDirection(float theta, float phi);
int nearestDirection(const glm::vec3& w);

// The three directions of the set around a query, with barycentric weights: non-negative,
// summing to 1, and reproducing the query where it lies inside their spherical triangle.
struct DirectionTriple {
    std::array<int, 3> index;
    std::array<float, 3> weight;
};
DirectionTriple nearestThree(float theta, float phi);

// The index-map texture (thesis fig. 4.1, 4.3): width x height texels over phi in [0, 2 pi)
// (x) and theta in [0, pi/2] (y, row 0 = theta 0), 6 channels: the three indices (as floats)
// and their weights, sampled at texel centres. The runtime looks up with nearest filtering.
Image buildIndexMap(int width, int height);

}  // namespace btf
