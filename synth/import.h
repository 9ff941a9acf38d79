// Measured BTF image sets in (README, "btf-synth", --from-images): a folder or zip of one
// rectified image per (light, view) pair, named as synth/import_names.h reads, becomes a raw
// BTF that stage 2 packs as usual.
//
// The angles in the names must form a known direction set (ubo2003-81, the thesis's
// ecke2012-81) or one the files define completely (every ring equally spaced in phi, ring 0
// the pole). Every (view, light) pair of the set must be there exactly once; all images have
// one square size with a power-of-two side. JPEG and PNG are 8- or 16-bit sRGB, decoded to
// linear; EXR is linear already. Coverage is 1 everywhere (a measured image has no empty
// border). Anything else stops with one line naming the file.
#pragma once

#include "synth/import_names.h"
#include "synth/raw_btf.h"

#include <filesystem>

namespace btf {

// Reads the image set at `path` (a folder, or a .zip file). Throws Error naming the file.
RawBtf importImageSet(const std::filesystem::path& path);

}  // namespace btf
