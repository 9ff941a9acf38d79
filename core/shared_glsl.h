// The code and constants the GPU and the CPU both need, compiled as C++ from the shader
// files (the one source; shaders/prelude.glsl says how such code is written):
//   shaders/shared_constants.glsl  kDirectionCount, the frame flag bits kFlag*, rayLift, the
//                                  uniform-block bindings, kMaxBtfLevels
//   shaders/directions.glsl        the direction set's rings, nearestDirection
//   shaders/grid.glsl              bilinear sampling on the height grid (Texture::sample)
//   shaders/mean_fit.glsl          the fitted mean ABRDF (evalMeanFit)
//   shaders/projection.glsl        the rectifying projection (RectifyingProjection::apply)
//   shaders/relief_cell.glsl       the surface's cells, heights, normals and cone ratios
//                                  (ReliefMap::cellAt, heightAt, normalAt, coneRatioAlong)
//   shaders/relief_step.glsl       the rules of relaxed cone stepping (traceRelief)
// All in namespace btf::glsl; the GLSL macros (OUT, INOUT, BTF_INLINE) stay defined.
#pragma once

#include "core/directions.h"

#include <glm/glm.hpp>

namespace btf::glsl {
#include "shaders/directions.glsl"
#include "shaders/grid.glsl"
#include "shaders/mean_fit.glsl"
#include "shaders/projection.glsl"
#include "shaders/relief_cell.glsl"
#include "shaders/relief_step.glsl"
#include "shaders/shared_constants.glsl"

}  // namespace btf::glsl
