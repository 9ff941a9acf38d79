// btf-synth merge: the partial raw BTFs of one scene (btf-synth --views I/N --raw-out) back
// into the whole raw BTF, which stage 2 then packs exactly as a single-process run would:
// each view's images depend only on the scene and that view (synth/trace.h, Determinism).
#pragma once

#include "synth/raw_btf.h"

#include <filesystem>
#include <string>
#include <vector>

namespace btf {

// Reads the headers first and refuses, with one line naming the part, before any pixel is
// read: a part traced from another scene (its btf:scene_hash is not `scene_hash`), of another
// resolution, a view held by two parts, or views that no part holds (naming the missing
// slices when the parts agree on N), a part of another direction set than `set`. Then reads
// every part into one raw BTF.
RawBtf mergeRawParts(const std::vector<std::filesystem::path>& parts, const std::string& scene_hash,
                     int resolution, const DirectionSet& set = DirectionSet::thesis());

}  // namespace btf
