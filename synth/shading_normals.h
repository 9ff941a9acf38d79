// The relief map's shading normals without its cone ratios, for the tracer.
//
// Cone ratios serve relief stepping only and cost seconds at 512^2 samples; the tracer needs
// ReliefMap::normalAt alone. This fills the heights and slopes exactly as
// core/relief_map.cpp's buildReliefMap does (README, "Surface": central differences of the
// volume height per unit u and v, one-sided at a non-tiled border, wrapped when tiled), so
// normalAt gives the same normals bit for bit (trace_test checks it against buildReliefMap).
// The cone channel is 0: never step through this map.
#pragma once

#include "core/image.h"
#include "core/relief_map.h"

namespace btf {

// height: 1 channel, at least 2 x 2; depth finite (0 allowed: every normal is then +z).
ReliefMap shadingNormalMap(const Image& height, float depth, bool tiled);

}  // namespace btf
