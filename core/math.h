// Small math helpers shared by the synthesizer and the runtime (GLM based).
#pragma once

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>

namespace btf {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 1.0f / kPi;

inline constexpr float radians(float degrees) {
    return degrees * (kPi / 180.0f);
}
inline constexpr float degrees(float radians) {
    return radians * (180.0f / kPi);
}

// Direction in tangent space (z = base normal, phi from +x towards +y), angles in radians.
inline glm::vec3 sphericalDirection(float theta, float phi) {
    const float sin_theta = std::sin(theta);
    return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), std::cos(theta)};
}

// Inverse of sphericalDirection for a unit vector: theta in [0, pi], phi in [0, 2 pi).
inline void sphericalAngles(const glm::vec3& w, float& theta, float& phi) {
    theta = std::acos(std::clamp(w.z, -1.0f, 1.0f));
    phi = std::atan2(w.y, w.x);
    if (phi < 0.0f) phi += 2.0f * kPi;
    if (phi >= 2.0f * kPi) phi = 0.0f;  // -0 rounding can land exactly on 2 pi
}

}  // namespace btf
