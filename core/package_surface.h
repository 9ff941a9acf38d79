// The parts of a package that come straight from the scene, without a BTF: the relief map,
// Ta / Td / Ts as uploaded, and the header fields the relief renderer needs. synth/pack.cpp
// adds the BTF parts on top; btf-check and the tests render relief-only packages with it.
#pragma once

#include "core/modes.h"
#include "core/package.h"
#include "core/scene.h"

#include <string>

namespace btf {

// The relief map texels (core/relief_map.h) for the scene's height field. A flat volume
// (depth 0) gets zero slopes: cone ratios are in height units and do not depend on depth.
Image packageReliefMap(const Scene& scene);

// A texture slot with `channels` (3 or 4) channels: grey replicated to RGB, a missing alpha
// 0 (the tracer reads 1- and 3-channel textures the same way). Throws Error naming `name`
// for other channel counts.
Image packageTexture(const Image& in, int channels, const std::string& name);

// The direction parts of a package, which depend on the volume's depth and tiling only: the
// index map of package.info's direction set (three nearest directions and weights,
// DirectionSet::buildIndexMap) and the
// projection map (the 6 parameters per view of core/projection.h viewProjection: one period
// of the surface when tiled, the projected volume's bounding box otherwise).
void addDirectionParts(Package& package, float depth, bool tiled);

// Whether the scene's package is stored compact: btf.storage = compact (any direction set; the
// reader computes the index maps from the package's own set).
bool compactStorage(const Scene& scene);

// Why `info`'s package cannot be rendered as relief, "" when it can: it has no surface
// (btf:surface "none", an image set imported without --height).
std::string reliefUnavailable(const PackageInfo& info);

// The mode a package renders `requested` in: without a surface, mixed falls back to BTF mode
// (one warning saying why) and relief is refused (Error saying why); otherwise `requested`.
RenderMode surfaceRenderMode(const PackageInfo& info, RenderMode requested);

// A package with the scene's header fields, relief map (or `relief` when given, e.g. built
// in parallel) and Ta / Td / Ts, and no BTF parts.
Package surfacePackage(const Scene& scene, const Image* relief = nullptr);

}  // namespace btf
