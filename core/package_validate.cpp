// Package validation: every attribute and part against the layout in core/package.h.
#include "core/package_internal.h"

#include "core/base_surface.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/names.h"
#include "core/ycbcr.h"

#include <cmath>

namespace btf {
namespace {

void checkFinite(const Image& image, const std::string& where, const std::string& name) {
    const long bad = findNonFinite(image);
    if (bad >= 0)
        throw Error(where + ": part '" + name + "' holds a non-finite value at texel " +
                    std::to_string(bad / image.channels));
}

void checkPart(const Image& image, const std::string& where, const std::string& name, int width,
               int height, int channels) {
    if (image.width != width || image.height != height || image.channels != channels)
        throw Error(where + ": part '" + name + "' is " + std::to_string(image.width) + "x" +
                    std::to_string(image.height) + " with " + std::to_string(image.channels) +
                    " channels, expected " + std::to_string(width) + "x" + std::to_string(height) +
                    " with " + std::to_string(channels));
    if (image.data.size() != size_t(width) * height * channels)
        throw Error(where + ": part '" + name + "' holds " + std::to_string(image.data.size()) +
                    " values, expected " + std::to_string(size_t(width) * height * channels));
    checkFinite(image, where, name);
}

// A texture part: 1 x 1 or the relief map's size.
void checkTexturePart(const Image& image, const Image& relief, const std::string& where,
                      const std::string& name, int channels) {
    if (image.width == 1 && image.height == 1)
        checkPart(image, where, name, 1, 1, channels);
    else
        checkPart(image, where, name, relief.width, relief.height, channels);
}

void checkIdentity(const PackageInfo& info, const std::string& where) {
    checkFormatVersion(info.format_version, where);
    if (info.format_version < 2 && info.storage != PackageStorage::Float)
        throw Error(where + ": btf:format_version 1 stores every part as float");
    try {
        info.directionSet();
    } catch (const Error& e) {
        throw Error(where + ": " + e.what());
    }
    if (info.color_space != kPackageColorSpace)
        throw Error(where + ": btf:color is \"" + info.color_space + "\", expected \"" +
                    kPackageColorSpace + "\"");
}

void checkLevels(const PackageInfo& info, const std::string& where) {
    if (!kResolution.admits(info.resolution) || !isPowerOfTwo(info.resolution))
        throw Error(where + ": btf:resolution " + std::to_string(info.resolution) +
                    " is not a power of two in " + rangeText(kResolution));
    const std::vector<int> expected = pyramidLevelSizes(info.resolution);
    if (info.level_sizes != expected)
        throw Error(where + ": btf:level_sizes \"" +
                    joinInts(info.level_sizes.data(), info.level_sizes.size()) +
                    "\" disagrees with btf:resolution " + std::to_string(info.resolution) +
                    " (expected \"" + joinInts(expected.data(), expected.size()) + "\")");
}

void checkComponents(const PackageInfo& info, const std::string& where) {
    for (int c = 0; c < 3; ++c) {
        if (!kComponents.admits(info.components[c]))
            throw Error(where + ": btf:components has " + std::to_string(info.components[c]) +
                        " for " + kChannelNames[c] + ", outside " + rangeText(kComponents));
        if (info.requested_components[c] < info.components[c])
            throw Error(where + ": btf:components exceeds btf:requested_components for " +
                        kChannelNames[c]);
    }
    const int levels = info.levels();
    if (int(info.level_components.size()) != levels)
        throw Error(where + ": btf:level_components has " +
                    std::to_string(info.level_components.size()) + " levels, btf:levels is " +
                    std::to_string(levels));
    std::array<int, 3> most{0, 0, 0};
    for (int k = 0; k < levels; ++k)
        for (int c = 0; c < 3; ++c) {
            const int kept = info.level_components[k][c];
            if (kept < 0 || kept > info.components[c])
                throw Error(where + ": btf:level_components gives level " + std::to_string(k) +
                            " " + kChannelNames[c] + " " + std::to_string(kept) +
                            " components, outside [0, " + std::to_string(info.components[c]) + "]");
            most[c] = std::max(most[c], kept);
        }
    if (most != info.components)
        throw Error(where + ": btf:components \"" + joinInts(info.components.data(), 3) +
                    "\" is not the most btf:level_components keeps (\"" + joinInts(most.data(), 3) +
                    "\")");
}

// The enums hold named values (the reader parsed them); what is left is their ranges and the
// base, which core/base_surface.h validates as the scene reader does.
void checkSettings(const PackageInfo& info, const std::string& where) {
    const bool impute = info.border == BorderMode::Impute;
    if (impute ? !kImputePasses.admits(info.impute_passes) : info.impute_passes != 0)
        throw Error(where + ": btf:border is \"" + borderName(info.border, info.impute_passes) +
                    "\", expected " + nameList<BorderMode>(", ") + "-N with N in " +
                    rangeText(kImputePasses));
    if (!std::isfinite(info.depth) || info.depth < 0.0f)
        throw Error(where + ": btf:depth is not a finite non-negative number");
    if (!std::isfinite(info.light_intensity) || info.light_intensity < 0.0f)
        throw Error(where + ": btf:light_intensity is not a finite non-negative number");
    try {
        BaseSurface::fromPackage(info);
    } catch (const Error& e) {
        throw Error(where + ": btf:base_shape " + toString(info.base_shape) + ": " + e.what());
    }
}

void checkMeanParts(const Package& p, const std::string& where) {
    const int views = p.info.directionSet().count();
    checkPart(p.mean, where, "mean", views, views, 3);
    if (p.mean_fit.has_value() != (p.info.mean == MeanMode::Fit))
        throw Error(where + (p.mean_fit ? ": part 'mean_fit' is present but btf:mean is direct"
                                        : ": btf:mean is fit but part 'mean_fit' is missing"));
    if (!p.mean_fit) return;
    // meanFitImage is always 4 x 1 x 3: only its values can be wrong.
    checkFinite(meanFitImage(*p.mean_fit), where, "mean_fit");
    const float s = p.mean_fit->shininess;
    if (!(s >= kMinFitShininess && s <= kMaxFitShininess))
        throw Error(where + ": part 'mean_fit' has shininess " + std::to_string(s) +
                    ", outside [1, 10000]");
}

void checkDirectionParts(const Package& p, const std::string& where) {
    const int views = p.info.directionSet().count();
    checkPart(p.index, where, "index", kIndexMapWidth, kIndexMapHeight, 3);
    checkPart(p.index_weight, where, "index_weight", kIndexMapWidth, kIndexMapHeight, 3);
    for (size_t i = 0; i < p.index.data.size(); ++i) {
        const float id = p.index.data[i];
        if (id < 0.0f || id > float(views - 1) || id != std::floor(id))
            throw Error(where + ": part 'index' texel " + std::to_string(i / 3) + " holds " +
                        std::to_string(id) + ", not a direction index");
        const float w = p.index_weight.data[i];
        // Weights come from barycentric coordinates: a little rounding outside [0, 1] is
        // fine, anything else is a broken map.
        if (w < -1e-4f || w > 1.0f + 1e-4f)
            throw Error(where + ": part 'index_weight' texel " + std::to_string(i / 3) +
                        " holds weight " + std::to_string(w) + ", outside [0, 1]");
    }
    checkPart(p.projection, where, "projection", 2, views, 3);
}

// The relief map has the height map's size, which the scene reader bounds by kHeightSize.
void checkSurfaceParts(const Package& p, const std::string& where) {
    if (!kHeightSize.admits(p.relief.width) || !kHeightSize.admits(p.relief.height) ||
        p.relief.channels != 4)
        throw Error(where + ": part 'relief' is " + std::to_string(p.relief.width) + "x" +
                    std::to_string(p.relief.height) + " with " + std::to_string(p.relief.channels) +
                    " channels, expected 4 channels and sides in " + rangeText(kHeightSize));
    checkPart(p.relief, where, "relief", p.relief.width, p.relief.height, 4);
    checkTexturePart(p.ambient, p.relief, where, "ambient", 3);
    checkTexturePart(p.diffuse, p.relief, where, "diffuse", 4);
    checkTexturePart(p.specular, p.relief, where, "specular", 4);
}

}  // namespace

void checkFormatVersion(int version, const std::string& where) {
    if (version < kOldestPackageFormatVersion || version > kPackageFormatVersion)
        throw Error(where + ": btf:format_version is " + std::to_string(version) +
                    ", this build reads " + std::to_string(kOldestPackageFormatVersion) + " to " +
                    std::to_string(kPackageFormatVersion));
}

void validateSurfacePackage(const Package& p, const std::string& where) {
    checkIdentity(p.info, where);
    checkLevels(p.info, where);
    checkComponents(p.info, where);
    checkSettings(p.info, where);
    checkSurfaceParts(p, where);
}

void validatePackage(const Package& p, const std::string& where) {
    validateSurfacePackage(p, where);
    const PackageLayout layout = packageLayout(p.info);
    checkPart(p.eigen, where, "eigen", layout.eigen_size.x, layout.eigen_size.y, 4);
    checkPart(p.weight, where, "weight", layout.weight_size.x, layout.weight_size.y, 4);
    checkMeanParts(p, where);
    checkDirectionParts(p, where);
}

}  // namespace btf
