// RGB <-> YCbCr for C++: the same code the shaders run (shaders/ycbcr.glsl, compiled as C++
// through shaders/prelude.glsl). BT.601 luma weights, full range, no offsets, linear float
// values; see the .glsl file for the exact properties (gray <-> zero chroma exactly).
//
// Channel order everywhere in the project (raw conversion, PCA, package): 0 = Y, 1 = Cb,
// 2 = Cr.
#pragma once

#include <glm/glm.hpp>

// Like every GLSL file used from C++, inside namespace btf::glsl (core/lighting.h).
namespace btf::glsl {
#include "shaders/ycbcr.glsl"
}  // namespace btf::glsl

namespace btf {

inline constexpr int kChannelCount = 3;  // Y, Cb, Cr
inline constexpr const char* kChannelNames[kChannelCount] = {"Y", "Cb", "Cr"};

inline glm::vec3 rgbToYCbCr(const glm::vec3& rgb) {
    return glsl::rgbToYCbCr(rgb);
}
inline glm::vec3 ycbcrToRgb(const glm::vec3& ycc) {
    return glsl::ycbcrToRgb(ycc);
}

// The same conversions as 3 x 3 matrices (row-major, out = M * in), for callers that want a
// uniform or a linear-algebra form; they agree with the functions up to float rounding.
inline glm::mat3 rgbToYCbCrMatrix() {
    using namespace glsl;
    // Rows: Y, Cb, Cr as weights of R, G, B.
    const glm::vec3 y(kYCbCrKr, kYCbCrKg, kYCbCrKb);
    const glm::vec3 cb = (glm::vec3(0, 0, 1) - y) * kYCbCrCbScale;
    const glm::vec3 cr = (glm::vec3(1, 0, 0) - y) * kYCbCrCrScale;
    return glm::transpose(glm::mat3(y, cb, cr));  // glm is column-major: columns -> rows
}
inline glm::mat3 ycbcrToRgbMatrix() {
    return glm::inverse(rgbToYCbCrMatrix());
}

}  // namespace btf
