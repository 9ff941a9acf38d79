#include "synth/import_names.h"

#include "core/error.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>

namespace btf {
namespace {

// Reads KEY and three digits from the front of `s`, advancing it.
bool takeAngle(std::string_view& s, std::string_view key, int& value) {
    if (s.size() < key.size() + 3 || s.substr(0, key.size()) != key) return false;
    value = 0;
    for (size_t i = key.size(); i < key.size() + 3; ++i) {
        if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
        value = value * 10 + (s[i] - '0');
    }
    s.remove_prefix(key.size() + 3);
    return true;
}

std::string lowerCase(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

}  // namespace

std::optional<ImageSetName> parseImageSetName(std::string_view file_name) {
    ImageSetName name;
    std::string_view s = file_name;
    if (s.size() < 6) return std::nullopt;
    // The separator after the first angle ("tlNNN") tells the namings apart.
    const char separator = s[5];
    if (separator == ' ') {
        name.naming = ImageSetNaming::Ubo2003;
    } else if (separator == '_') {
        name.naming = ImageSetNaming::Utia;
    } else {
        return std::nullopt;
    }
    const std::string sep(1, separator);
    const std::array<std::string, 4> keys{"tl", sep + "pl", sep + "tv", sep + "pv"};
    std::array<int*, 4> values{&name.light_theta, &name.light_phi, &name.view_theta,
                               &name.view_phi};
    for (size_t k = 0; k < keys.size(); ++k) {
        if (!takeAngle(s, keys[k], *values[k])) return std::nullopt;
    }
    if (s.empty() || s[0] != '.') return std::nullopt;
    name.extension = lowerCase(s.substr(1));
    const bool known = name.naming == ImageSetNaming::Ubo2003
                           ? name.extension == "jpg" || name.extension == "jpeg"
                           : name.extension == "png" || name.extension == "exr";
    if (!known) return std::nullopt;
    if (name.light_theta > 90 || name.view_theta > 90 || name.light_phi > 359 ||
        name.view_phi > 359)
        return std::nullopt;
    return name;
}

DirectionSet directionSetFromAngles(const std::vector<std::pair<int, int>>& angles) {
    for (const DirectionSet* set : {&DirectionSet::ubo2003(), &DirectionSet::thesis()}) {
        if (int(angles.size()) != set->count()) continue;
        std::vector<int> hit(size_t(set->count()), 0);
        bool all = true;
        for (const auto& [theta, phi] : angles) {
            const int i = set->find(float(theta), float(phi));
            if (i < 0 || hit[size_t(i)]++) all = false;
        }
        if (all) return *set;
    }
    // A set the names define: rings by theta, each equally spaced in phi.
    std::map<int, std::vector<int>> rings;
    for (const auto& [theta, phi] : angles) rings[theta].push_back(phi);
    std::vector<DirectionRing> out;
    for (auto& [theta, phis] : rings) {
        std::sort(phis.begin(), phis.end());
        const int n = int(phis.size());
        for (int j = 0; j < n; ++j) {
            const float expected = float(phis[0]) + 360.0f * float(j) / float(n);
            if (std::abs(float(phis[size_t(j)]) - expected) > 0.5f)
                throw Error("the names' angles form no known direction set, and ring theta " +
                            std::to_string(theta) + " is not equally spaced in phi");
        }
        out.push_back({float(theta), n, float(phis[0])});
    }
    return DirectionSet("images-" + std::to_string(angles.size()), std::move(out));
}

}  // namespace btf
