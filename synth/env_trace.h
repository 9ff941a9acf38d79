// The Embree ground truth under an environment light (core/environment.h): one rectified
// image (thesis eq. 3.9) of the scene lit by its light.environment, direct light only.
//
// Converged (renderEnvironmentImage): at each primary hit (the tracer's sample positions,
// normals, textures and visibility rules, synth/trace.h) light.samples pairs of directions,
// one drawn from the environment's piecewise-constant distribution and one from the hit's
// BRDF (synth/sampling.h LobeMixture), combined by multiple importance sampling with the
// balance heuristic (Veach & Guibas 1995, "Optimally Combining Sampling Techniques for Monte
// Carlo Rendering", SIGGRAPH), each with a shadow ray. Pixel = Ta + the estimate, averaged
// over the pixel's samples that hit; A = coverage. Seeded per (view, pixel, sample, draw),
// so the image does not depend on the thread count.
// Only what the scene calls for: no shadow rays on a flat field (nothing above the horizon
// is in the way) or from walls and points at the top height; a uniform sky over a Lambert
// surface without specular has a closed form on a flat field (albedo x L on the top, half
// that on the block's side walls, whose lower half-hemisphere sees the black ground) and
// takes no samples at all.
//
// Discretized (renderDiscretizedEnvironmentImage): what the BTF and the relief renderer see,
// the environment folded onto the 81 light directions (directionIrradiance):
// Ta + sum_i E_i (image_i - Ta), image_i the tracer's image for light direction i at E0 = 1.
#pragma once

#include "core/directions.h"
#include "core/environment.h"
#include "core/image.h"
#include "core/scene.h"
#include "synth/trace.h"

namespace btf {

// The scene must have an environment (Error otherwise) and no interreflection (Error: only
// direct environment light is simulated). The directional light is not part of the image.
Image renderEnvironmentImage(const Scene& scene, const Direction& view,
                             TraceStats* stats = nullptr);
Image renderDiscretizedEnvironmentImage(const Scene& scene, const Direction& view,
                                        TraceStats* stats = nullptr);

}  // namespace btf
