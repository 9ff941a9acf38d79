// What a package or a partial raw BTF was made from, as one short string: a batch skips a
// package whose btf:content_hash equals the scene's, and a merge refuses parts of another
// scene (README, "Batch synthesis and Slurm").
#pragma once

#include "core/scene.h"

#include <string>

namespace btf {

// Raised whenever a change alters what btf-synth writes for the same scene (and so the golden
// outputs): packages made by an older program are then redone by a batch, never reused.
inline constexpr int kSynthesisVersion = 5;

// "btf-synth synthesis 1, package 1, raw 1": the versions the hash covers.
std::string programVersion();

// 16 hex digits of a 64-bit FNV-1a hash over programVersion(), the effective scene JSON
// (Scene::json: the file, --set and --seed applied, defaults filled in) and the loaded height
// map and textures (a texture file may change under the same name). Not a security hash: it
// tells apart runs, not adversaries.
std::string contentHash(const Scene& scene);

}  // namespace btf
