// RGB <-> YCbCr, written once for GLSL and C++ (shaders/prelude.glsl; C++ callers use
// core/ycbcr.h, which includes this file inside namespace btf::glsl). The synthesizer converts the BTF images with rgbToYCbCr before filtering
// and compression (thesis 3.3); the BTF renderer turns the decompressed sum back with
// ycbcrToRgb (thesis algorithm 3, line 11). Both sides must use this same pair.
//
// Matrix: ITU-R BT.601 luma weights (Kr = 0.299, Kb = 0.114), full range, no offsets:
// values are linear floats, so Y has the range of the RGB input and Cb, Cr are centred on 0
// (Cb, Cr in [-0.5, 0.5] for RGB in [0, 1]). Nothing is clamped; the pair is an exact
// linear inverse up to float rounding.
//
// The formulas are arranged so that a gray input (R = G = B) gives Cb = Cr = 0 exactly in
// float arithmetic (Y is G plus weighted differences that are exactly 0), and Cb = Cr = 0
// gives R = G = B = Y exactly on the way back. Grayscale surfaces therefore have chroma
// channels of exact zeros, which the PCA detects as "no variance" (README, "Conventions").
#ifndef BTF_YCBCR_GLSL
#define BTF_YCBCR_GLSL

#include "prelude.glsl"

const float kYCbCrKr = 0.299f;
const float kYCbCrKb = 0.114f;
const float kYCbCrKg = 1.0f - kYCbCrKr - kYCbCrKb;
// Scale of B - Y to Cb and of R - Y to Cr: 1 / (2 (1 - Kb)) and 1 / (2 (1 - Kr)).
const float kYCbCrCbScale = 0.5f / (1.0f - kYCbCrKb);
const float kYCbCrCrScale = 0.5f / (1.0f - kYCbCrKr);

// (R, G, B) -> (Y, Cb, Cr).
BTF_INLINE vec3 rgbToYCbCr(vec3 rgb) {
    float y = rgb.y + kYCbCrKr * (rgb.x - rgb.y) + kYCbCrKb * (rgb.z - rgb.y);
    return vec3(y, (rgb.z - y) * kYCbCrCbScale, (rgb.x - y) * kYCbCrCrScale);
}

// (Y, Cb, Cr) -> (R, G, B), the inverse of rgbToYCbCr.
BTF_INLINE vec3 ycbcrToRgb(vec3 ycc) {
    float r_minus_y = ycc.z / kYCbCrCrScale;
    float b_minus_y = ycc.y / kYCbCrCbScale;
    float g = ycc.x - (kYCbCrKr * r_minus_y + kYCbCrKb * b_minus_y) / kYCbCrKg;
    return vec3(ycc.x + r_minus_y, g, ycc.x + b_minus_y);
}

#endif  // BTF_YCBCR_GLSL
