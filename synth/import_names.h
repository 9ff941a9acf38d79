// File names of measured BTF image sets (README, "btf-synth"): one image per (light, view)
// pair, the angles in whole degrees in the name, and the direction set those angles form.
// Pure functions (no file is touched), so that they can be fuzzed.
#pragma once

#include "core/directions.h"

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace btf {

enum class ImageSetNaming {
    Ubo2003,  // Bonn UBO2003 / ATRIUM: "tl015 pl000 tv030 pv120.jpg"
    Utia,     // UTIA: "tl015_pl000_tv030_pv120.png" (or .exr)
};

struct ImageSetName {
    ImageSetNaming naming = ImageSetNaming::Ubo2003;
    int light_theta = 0, light_phi = 0, view_theta = 0, view_phi = 0;  // degrees
    std::string extension;  // lower case, without the dot: jpg, png, exr
};

// The angles of `file_name` (no directory): "tl%03d pl%03d tv%03d pv%03d.jpg" (UBO2003,
// extension jpg or jpeg) or "tl%03d_pl%03d_tv%03d_pv%03d.png|exr" (UTIA), three digits each,
// theta in 0..90, phi in 0..359; nullopt for anything else.
std::optional<ImageSetName> parseImageSetName(std::string_view file_name);

// The direction set that the (theta, phi) pairs in degrees (each direction once) form:
// a known set when every pair is one of its directions and none is missing, else the set
// they define ("images-N"). Throws Error saying what does not fit.
DirectionSet directionSetFromAngles(const std::vector<std::pair<int, int>>& angles);

}  // namespace btf
