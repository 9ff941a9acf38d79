#include "core/degrees.h"

#include <cmath>
#include <stdexcept>

namespace btf {

std::optional<std::pair<float, float>> parseDegreePair(const std::string& text) {
    const auto comma = text.find(',');
    if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
        return std::nullopt;
    const std::string t = text.substr(0, comma), p = text.substr(comma + 1);
    try {
        size_t used_theta = 0, used_phi = 0;
        const float theta = std::stof(t, &used_theta);
        const float phi = std::stof(p, &used_phi);
        if (used_theta != t.size() || used_phi != p.size()) return std::nullopt;
        return std::make_pair(theta, phi);
    } catch (const std::logic_error&) {  // std::invalid_argument, std::out_of_range
        return std::nullopt;
    }
}

float wrapDegrees360(float phi) {
    float p = std::fmod(phi, 360.0f);
    if (p < 0.0f) p += 360.0f;
    return p >= 360.0f ? 0.0f : p;  // fmod of a tiny negative can round back up to 360
}

}  // namespace btf
