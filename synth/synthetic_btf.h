// BTFs made in code, for tests and benchmarks that must not wait for (or depend on) the
// ray tracer: exact low-rank BTFs with known structure, and a procedural shaded surface with
// parallax, shadowing and the empty borders of a rectified solid block.
#pragma once

#include "synth/raw_btf.h"

#include <cstdint>

namespace btf {

// rgb(view, light, pixel, c) = sum_{i < rank} a_i(pixel) b_i^c(view, light) with random
// smooth a_i and random b_i (seeded), every pixel fully covered. Every pyramid level of every
// YCbCr channel then has rank <= `rank` (filtering and colour conversion are linear and the
// same for all images), so PCA with `rank` components reconstructs it exactly. With
// `grayscale` the three channels are equal (Cb = Cr = 0).
RawBtf syntheticLowRankBtf(int resolution, int rank, uint64_t seed, bool grayscale = false);

// A bumpy height field (depth relative to the side) with red bumps and green gaps (or gray
// with `grayscale`), seen through the rectifying projection of every view: each pixel shows
// the surface point its view ray meets (a few fixed-point steps), Lambert + Blinn-Phong
// shading with a soft self-shadowing term, and pixels whose ray leaves the unit square are
// empty (coverage 0), as the corners of a rectified block are. Deterministic in `seed`.
RawBtf syntheticSurfaceBtf(int resolution, float depth, uint64_t seed, bool grayscale = false);

}  // namespace btf
