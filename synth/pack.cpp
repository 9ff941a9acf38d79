#include "synth/pack.h"

#include "core/directions.h"
#include "core/error.h"
#include "core/package_surface.h"
#include "core/projection.h"
#include "core/relief_map.h"

#include <tbb/parallel_for.h>

#include <string>

namespace btf {

Package packBtf(const CompressedBtf& btf, const Scene& scene, const Image* relief) {
    // The scene's parts (header fields, relief map, Ta / Td / Ts), then the BTF's.
    Package p = surfacePackage(scene, relief);
    PackageInfo& info = p.info;
    info.resolution = btf.resolution;
    info.level_sizes = btf.level_sizes;
    info.components = btf.componentSlots();
    info.requested_components = btf.requested_components;
    for (const auto& level : btf.levels)
        info.level_components.push_back(
            {level[0].components(), level[1].components(), level[2].components()});
    info.border = borderModeName(btf.border, btf.impute_passes);
    info.mean = btf.mean_mode == MeanMode::Fit ? "fit" : "direct";

    const PackageLayout layout = packageLayout(info.level_sizes, info.components);
    const int levels = btf.levelCount();
    constexpr int kViews = kDirectionCount;

    // Eigen map: tile (k, g) holds 4 components of one channel for all 81 x 81 directions.
    p.eigen = Image(layout.eigen_size.x, layout.eigen_size.y, 4);
    p.weight = Image(layout.weight_size.x, layout.weight_size.y, 4);
    tbb::parallel_for(0, levels * 3, [&](int task) {
        const int k = task / 3, c = task % 3;
        const ChannelBasis& b = btf.levels[k][c];
        const int s = btf.level_sizes[k];
        for (int j = 0; j < b.components(); ++j) {
            const int g = layout.group(c, j), lane = j % kComponentsPerTexel;
            for (int view = 0; view < kViews; ++view)
                for (int light = 0; light < kViews; ++light) {
                    const glm::ivec2 t = layout.eigenTexel(k, g, view, light);
                    p.eigen.at(t.x, t.y, lane) = b.eigen(view * kViews + light, j);
                }
            const glm::ivec2 o = layout.weightTileOrigin(k, g);
            for (int y = 0; y < s; ++y)
                for (int x = 0; x < s; ++x)
                    p.weight.at(o.x + x, o.y + y, lane) = b.weights(Eigen::Index(y) * s + x, j);
        }
    });

    p.mean = Image(kViews, kViews, 3);
    for (int view = 0; view < kViews; ++view)
        for (int light = 0; light < kViews; ++light)
            for (int c = 0; c < 3; ++c)
                p.mean.at(light, view, c) = btf.mean[(size_t(view) * kViews + light) * 3 + c];
    p.mean_fit = btf.mean_fit;

    const Image index = buildIndexMap(kIndexMapWidth, kIndexMapHeight);
    p.index = Image(kIndexMapWidth, kIndexMapHeight, 3);
    p.index_weight = Image(kIndexMapWidth, kIndexMapHeight, 3);
    for (size_t t = 0; t < index.texelCount(); ++t)
        for (int c = 0; c < 3; ++c) {
            p.index.data[t * 3 + c] = index.data[t * 6 + c];
            p.index_weight.data[t * 3 + c] = index.data[t * 6 + 3 + c];
        }

    p.projection = Image(2, kViews, 3);
    for (int view = 0; view < kViews; ++view) {
        const Direction d = direction(view);
        const std::array<float, 6> q =
            rectifyingProjection(d.theta, d.phi, scene.depth).parameters();
        for (int i = 0; i < 6; ++i) p.projection.at(i / 3, view, i % 3) = q[size_t(i)];
    }

    return p;
}

}  // namespace btf
