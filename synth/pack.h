// Packing (thesis 3.3.3 fig. 3.9, 4.1.1): the compressed BTF and the scene's textures become
// the package's parts, laid out as core/package.h documents: eigen map and weight map (one
// texture each for all levels and components), mean ABRDF (and the fit), index map
// (buildIndexMap), projection map (6 parameters per view, rectifyingProjection), relief map
// (buildReliefMap) and Ta, Td, Ts.
#pragma once

#include "core/package.h"
#include "core/scene.h"
#include "synth/compress.h"
#include "synth/raw_btf.h"

namespace btf {

// Builds the package in memory (no file written). The scene supplies the textures, the
// height map, depth, models and the JSON/seed for the header; the compressed BTF the rest.
// `relief`, when given, is packageReliefMap(scene) (core/package_surface.h) computed
// beforehand. Throws Error if the scene's textures cannot be packed (a channel count other
// than 1, 3 or 4, or the relief map refuses the height map).
Package packBtf(const CompressedBtf& btf, const Scene& scene, const Image* relief = nullptr);

// The parts of packBtf's package that come from the scene alone: the header's scene fields,
// the relief map, Ta, Td, Ts, the index and projection maps (stage 2 builds them while the
// PCA runs, so that only the BTF's parts are left for after it).
Package packSurface(const Scene& scene, const Image* relief = nullptr);
// packBtf on the parts packSurface(scene) built: the same package.
Package packBtf(const CompressedBtf& btf, const Scene& scene, Package surface);

// RGB MSE of the package's own reconstruction (core/package.h reconstructImage: all levels
// and the direct mean) against `raw` over the pixels `raw` covers, mean over the channels: the
// figure CompressStats::rgb_mse gives for the compression, here from the package's stored
// values. `raw` must have the package's resolution.
double packageRgbMse(const Package& package, const RawBtf& raw);

}  // namespace btf
