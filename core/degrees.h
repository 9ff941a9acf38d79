// Parsing of "THETA,PHI" direction arguments (degrees) shared by the command lines.
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace btf {

// "THETA,PHI" -> (theta, phi) in degrees, exactly two numbers and nothing else; nullopt when
// malformed. Values are not range-checked (callers name their own limits) and may be
// non-finite only if the text spells inf/nan, which callers reject with their range check.
std::optional<std::pair<float, float>> parseDegreePair(const std::string& text);

// phi wrapped into [0, 360): the same direction always gets the same value (and the same
// RNG stream in the tracer).
float wrapDegrees360(float phi);

}  // namespace btf
