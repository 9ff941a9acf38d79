// Package layout math: pyramid level sizes, where each group's texels lie, values by meaning.
#include "core/package_internal.h"

#include "core/error.h"

#include <algorithm>
#include <charconv>

namespace btf {

std::string joinInts(const int* values, size_t count, char sep) {
    std::string s;
    for (size_t i = 0; i < count; ++i) {
        if (i) s += sep;
        s += std::to_string(values[i]);
    }
    return s;
}

std::vector<int> parseInts(const std::string& text, const std::string& what) {
    std::vector<int> out;
    size_t pos = 0;
    while (pos <= text.size()) {
        const size_t end = std::min(text.find(',', pos), text.size());
        int value = 0;
        const char* first = text.data() + pos;
        const char* last = text.data() + end;
        const auto result = std::from_chars(first, last, value);
        if (first == last || result.ec != std::errc() || result.ptr != last || value < 0)
            throw Error(what + " is \"" + text + "\", not a list of non-negative integers");
        out.push_back(value);
        pos = end + 1;
    }
    return out;
}

std::vector<std::pair<std::string, const Image*>> partsOf(const Package& p,
                                                          const Image* fit_image) {
    std::vector<std::pair<std::string, const Image*>> parts;
    for (const PartEntry& part : kParts) {
        if (part.image)
            parts.push_back({part.name, &(p.*part.image)});
        else if (p.mean_fit)
            parts.push_back({part.name, fit_image});
    }
    return parts;
}

std::vector<int> pyramidLevelSizes(int resolution) {
    std::vector<int> sizes;
    if (resolution < 1) return sizes;
    int s = resolution;
    sizes.push_back(s);
    while (s > 4) {
        s = (s + 1) / 2;
        sizes.push_back(s);
    }
    return sizes;
}

glm::ivec2 PackageLayout::weightTileOrigin(int level, int group) const {
    if (level == 0) return {group * level_sizes[0], 0};
    int x = 0;
    for (int k = 1; k < level; ++k) x += groups * level_sizes[k];
    return {x + group * level_sizes[level], level_sizes[0]};
}

PackageLayout packageLayout(const std::vector<int>& level_sizes,
                            const std::array<int, 3>& components, int direction_count) {
    PackageLayout layout;
    layout.level_sizes = level_sizes;
    layout.directions = direction_count;
    layout.components = components;
    int first = 0;
    for (int c = 0; c < 3; ++c) {
        layout.group_count[c] =
            (std::max(components[c], 0) + kComponentsPerTexel - 1) / kComponentsPerTexel;
        layout.first_group[c] = first;
        first += layout.group_count[c];
    }
    layout.groups = first;
    const int levels = int(level_sizes.size());
    if (layout.groups == 0 || levels == 0) return layout;  // 1 x 1 placeholders
    layout.eigen_size = {direction_count * levels, direction_count * layout.groups};
    int rest = 0;
    for (int k = 1; k < levels; ++k) rest += level_sizes[k];
    layout.weight_size = {layout.groups * std::max(level_sizes[0], rest),
                          level_sizes[0] + (levels > 1 ? level_sizes[1] : 0)};
    return layout;
}

PackageLayout packageLayout(const PackageInfo& info) {
    return packageLayout(info.level_sizes, info.components, info.directionSet().count());
}

float eigenValue(const Package& package, const PackageLayout& layout, int level, int channel,
                 int component, int view, int light) {
    const glm::ivec2 t = layout.eigenTexel(level, layout.group(channel, component), view, light);
    return package.eigen.at(t.x, t.y, component % kComponentsPerTexel);
}

float weightValue(const Package& package, const PackageLayout& layout, int level, int channel,
                  int component, int x, int y) {
    const glm::ivec2 o = layout.weightTileOrigin(level, layout.group(channel, component));
    return package.weight.at(o.x + x, o.y + y, component % kComponentsPerTexel);
}

glm::vec3 meanValue(const Package& package, int view, int light) {
    const float* t = package.mean.texel(light, view);
    return {t[0], t[1], t[2]};
}

namespace {

// Bytes per texel channel and channels of part `name` on the GPU, as runtime/textures.cpp
// uploads it (tests/gl/btf_renderer_test.cpp checks that the two agree).
std::pair<size_t, int> gpuTexel(const PackageInfo& info, const std::string& name, int channels) {
    const bool compact = info.storage == PackageStorage::Compact;
    if (name == "relief") return {compact ? 2 : 4, 2};  // height, cone ratio
    if (name == "index") return {1, channels};
    if (name == "index_weight") return {compact ? 1 : 4, channels};
    if (name == "eigen" || name == "weight") return {compact ? 2 : 4, channels};
    const int colour = name == "ambient" ? 0 : name == "diffuse" ? 1 : name == "specular" ? 2 : -1;
    if (colour < 0) return {4, channels};
    switch (info.colour_encoding[size_t(colour)]) {
        case PartEncoding::Half:
            return {2, channels};
        case PartEncoding::Srgb8:
        case PartEncoding::Unorm8:
            return {1, channels};
        default:
            return {4, channels};
    }
}

}  // namespace

std::vector<std::pair<std::string, size_t>> packagePartBytes(const Package& package) {
    std::vector<std::pair<std::string, size_t>> bytes;
    Image fit;
    if (package.mean_fit) fit = meanFitImage(*package.mean_fit);
    for (const auto& [name, image] : partsOf(package, &fit)) {
        const auto [channel_bytes, channels] = gpuTexel(package.info, name, image->channels);
        bytes.push_back({name, image->texelCount() * size_t(channels) * channel_bytes});
    }
    return bytes;
}

}  // namespace btf
