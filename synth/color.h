// Colour conversion of whole BTF images: interleaved linear RGB to one YCbCr plane and back,
// with the per-texel conversion of core/ycbcr.h (BT.601, full range, no offsets).
#pragma once

#include <cstddef>

namespace btf {

// Writes channel `channel` (0 = Y, 1 = Cb, 2 = Cr) of `count` interleaved RGB texels
// (rgb[3 i + 0..2]) to plane[i].
void rgbToYCbCrPlane(const float* rgb, size_t count, int channel, float* plane);
// The three planes at once (Y, Cb, Cr at planes + c count), each as rgbToYCbCrPlane writes it.
void rgbToYCbCrPlanes(const float* rgb, size_t count, float* planes);

// Writes all three channels: ycc[3 i + c] from rgb[3 i + 0..2]. In place (ycc == rgb) works.
void rgbToYCbCr(const float* rgb, size_t count, float* ycc);

// The inverse: rgb[3 i + 0..2] from ycc[3 i + c]. In place works.
void ycbcrToRgb(const float* ycc, size_t count, float* rgb);

}  // namespace btf
