// Image comparison for btf-check: metrics, resolving supersampled GL renders, and the
// false-colour difference / side-by-side pictures.
//
// All images here are RGBA floats, A = coverage in [0, 1] (synth/trace.h, runtime/headless.h),
// row 0 at the top.
#pragma once

#include "check/check.h"
#include "core/image.h"

namespace btf {

// Coverage above this counts as "covered" for agreement and for the RGB statistics.
inline constexpr float kCoverageThreshold = 0.5f;

// The false-colour scale of differenceImage: |error| at or below kDiffScaleLow is black, at or
// above kDiffScaleHigh red, log-uniform between (blue, cyan, green, yellow, red).
inline constexpr float kDiffScaleLow = 1e-5f;
inline constexpr float kDiffScaleHigh = 1e-1f;

// gl and embree: same size, 4 channels (Error otherwise).
PairMetrics compareRenders(const Image& gl, const Image& embree);

// A render of (w * fx) x (h * fy) pixels (one sample each) back to w x h, the tracer's way:
// coverage = the fraction of the fx * fy samples covered (A > 0.5), RGB = the mean over the
// covered ones (0 where none is).
Image resolveSamples(const Image& fine, int fx, int fy);

// Per pixel: where both cover, the largest |GL - Embree| over RGB on the scale above; where
// only GL covers magenta, only Embree white; where neither, dark grey.
Image differenceImage(const Image& gl, const Image& embree);

// GL | Embree | difference, each panel scaled up by `scale` (nearest), 1-pixel grey gaps. The
// radiance panels are sRGB-encoded (clamped to [0, 1]) and show empty pixels in dark grey.
Image sideBySide(const Image& gl, const Image& embree, const Image& difference, int scale);

}  // namespace btf
