#include "synth/pack.h"

#include "core/directions.h"
#include "core/error.h"
#include "core/package_storage.h"
#include "core/package_surface.h"
#include "core/projection.h"
#include "core/relief_map.h"

#include "core/ycbcr.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <utility>
#include <vector>

#include <string>

namespace btf {

Package packSurface(const Scene& scene, const Image* relief) {
    Package p = surfacePackage(scene, relief);
    addDirectionParts(p, scene.depth, scene.tiled);
    // Builds the compact index codes that compactBtfParts will read from their cache.
    if (compactStorage(scene)) compactIndexCodes(p.info.directionSet());
    return p;
}

Package packBtf(const CompressedBtf& btf, const Scene& scene, const Image* relief) {
    return packBtf(btf, scene, packSurface(scene, relief));
}

Package packBtf(const CompressedBtf& btf, const Scene& scene, Package surface) {
    // The scene's parts (header fields, relief map, Ta / Td / Ts, index and projection maps),
    // then the BTF's.
    Package p = std::move(surface);
    PackageInfo& info = p.info;
    info.resolution = btf.resolution;
    info.level_sizes = btf.level_sizes;
    info.components = btf.componentSlots();
    info.requested_components = btf.requested_components;
    for (const auto& level : btf.levels)
        info.level_components.push_back(
            {level[0].components(), level[1].components(), level[2].components()});
    info.border = btf.border;
    info.impute_passes = btf.border == BorderMode::Impute ? btf.impute_passes : 0;
    info.mean = btf.mean_mode;

    const PackageLayout layout = packageLayout(info);
    const int levels = btf.levelCount();
    const int views = layout.directions;
    if (btf.directions != info.directionSet() ||
        btf.mean.size() != size_t(views) * size_t(views) * 3)
        throw Error("package: the BTF's direction set " + btf.directions.name() +
                    " is not the scene's btf.directions " + scene.btf.directions.name());

    // Eigen map: tile (k, g) holds 4 components of one channel for all n x n directions.
    p.eigen = Image(layout.eigen_size.x, layout.eigen_size.y, 4);
    p.weight = Image(layout.weight_size.x, layout.weight_size.y, 4);
    tbb::parallel_for(0, levels * 3, [&](int task) {
        const int k = task / 3, c = task % 3;
        const ChannelBasis& b = btf.levels[k][c];
        const int s = btf.level_sizes[k];
        for (int j = 0; j < b.components(); ++j) {
            const int g = layout.group(c, j), lane = j % kComponentsPerTexel;
            for (int view = 0; view < views; ++view)
                for (int light = 0; light < views; ++light) {
                    const glm::ivec2 t = layout.eigenTexel(k, g, view, light);
                    p.eigen.at(t.x, t.y, lane) = b.eigen(view * views + light, j);
                }
            const glm::ivec2 o = layout.weightTileOrigin(k, g);
            for (int y = 0; y < s; ++y)
                for (int x = 0; x < s; ++x)
                    p.weight.at(o.x + x, o.y + y, lane) = b.weights(Eigen::Index(y) * s + x, j);
        }
    });

    p.mean = Image(views, views, 3);
    for (int view = 0; view < views; ++view)
        for (int light = 0; light < views; ++light)
            for (int c = 0; c < 3; ++c)
                p.mean.at(light, view, c) = btf.mean[(size_t(view) * views + light) * 3 + c];
    p.mean_fit = btf.mean_fit;

    if (compactStorage(scene)) compactBtfParts(p);
    return p;
}

namespace {

// Squared RGB error and covered-pixel count of one view's n images, reconstructed as
// reconstructImage does (levels coarse to fine into one YCbCr image, then RGB).
std::pair<double, double> viewError(const Package& p, const PackageLayout& layout,
                                    const RawBtf& raw, int view) {
    const int r = p.info.resolution;
    const float* mask = raw.viewMask(view);
    std::vector<glm::vec3> ycc(size_t(r) * r);
    double sum = 0.0, count = 0.0;
    for (int light = 0; light < layout.directions; ++light) {
        std::fill(ycc.begin(), ycc.end(), meanValue(p, view, light));
        for (int k = 0; k < p.info.levels(); ++k)
            for (int c = 0; c < 3; ++c)
                for (int j = 0; j < p.info.level_components[size_t(k)][size_t(c)]; ++j) {
                    const float e = eigenValue(p, layout, k, c, j, view, light);
                    for (int y = 0; y < r; ++y)
                        for (int x = 0; x < r; ++x)
                            ycc[size_t(y) * r + x][c] +=
                                weightValue(p, layout, k, c, j, x >> k, y >> k) * e;
                }
        const float* rgb = raw.image(view, light);
        for (size_t px = 0; px < ycc.size(); ++px) {
            if (!(mask[px] > 0.0f)) continue;
            const glm::vec3 d =
                ycbcrToRgb(ycc[px]) - glm::vec3(rgb[3 * px], rgb[3 * px + 1], rgb[3 * px + 2]);
            sum += double(glm::dot(d, d));
            count += 1.0;
        }
    }
    return {sum, count};
}

}  // namespace

double packageRgbMse(const Package& package, const RawBtf& raw) {
    if (raw.resolution != package.info.resolution)
        throw Error("packageRgbMse: the raw BTF's resolution differs from the package's");
    const PackageLayout layout = packageLayout(package.info);
    if (raw.count() != layout.directions)
        throw Error("packageRgbMse: the raw BTF's direction set differs from the package's");
    std::vector<std::pair<double, double>> views(size_t(layout.directions));
    tbb::parallel_for(0, layout.directions,
                      [&](int v) { views[size_t(v)] = viewError(package, layout, raw, v); });
    double sum = 0.0, count = 0.0;
    for (const auto& [s, n] : views) sum += s, count += n;
    return count > 0.0 ? sum / (3.0 * count) : 0.0;
}

}  // namespace btf
