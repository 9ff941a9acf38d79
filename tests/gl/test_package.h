// A small valid package built from core alone (no synthesizer): random eigen-ABRDFs, weights
// and means in the package layout, the real index and projection maps, and the relief map of
// a smooth random height field. For the GL tests, which link btf::runtime only.
#pragma once

#include "core/directions.h"
#include "core/package.h"
#include "core/package_surface.h"
#include "core/projection.h"
#include "core/relief_map.h"

#include <cmath>
#include <random>

namespace btf::test {

struct TestPackageOptions {
    int resolution = 16;
    std::array<int, 3> components{5, 2, 1};  // partial texel groups on purpose
    bool tiled = true;
    bool fit = false;
    float depth = 0.08f;
    int height_size = 16;
    uint32_t seed = 3;
};

inline Package makeTestPackage(const TestPackageOptions& o = {}) {
    std::mt19937 rng(o.seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Package p;
    PackageInfo& info = p.info;
    info.resolution = o.resolution;
    info.level_sizes = pyramidLevelSizes(o.resolution);
    info.components = o.components;
    info.requested_components = o.components;
    const int levels = info.levels();
    for (int k = 0; k < levels; ++k) {
        // coarser levels keep fewer components, as a real PCA of fewer pixels may
        std::array<int, 3> kept = o.components;
        for (int& n : kept) n = std::max(0, n - k);
        info.level_components.push_back(kept);
    }
    info.mean = o.fit ? MeanMode::Fit : MeanMode::Direct;
    info.depth = o.depth;
    info.tiled = o.tiled;
    info.diffuse_model = DiffuseModel::Lambert;
    info.specular_model = SpecularModel::BlinnPhong;
    const PackageLayout layout = packageLayout(info.level_sizes, info.components);

    p.eigen = Image(layout.eigen_size.x, layout.eigen_size.y, 4);
    p.weight = Image(layout.weight_size.x, layout.weight_size.y, 4);
    for (int k = 0; k < levels; ++k)
        for (int c = 0; c < 3; ++c)
            for (int j = 0; j < info.level_components[k][c]; ++j) {
                const int g = layout.group(c, j), lane = j % kComponentsPerTexel;
                for (int view = 0; view < kDirectionCount; ++view)
                    for (int light = 0; light < kDirectionCount; ++light) {
                        const glm::ivec2 t = layout.eigenTexel(k, g, view, light);
                        p.eigen.at(t.x, t.y, lane) = unit(rng) - 0.5f;
                    }
                const glm::ivec2 origin = layout.weightTileOrigin(k, g);
                const int s = info.level_sizes[k];
                // weights shrink with the level so the sum stays of order 1
                for (int y = 0; y < s; ++y)
                    for (int x = 0; x < s; ++x)
                        p.weight.at(origin.x + x, origin.y + y, lane) =
                            (unit(rng) - 0.5f) / float(1 + j);
            }
    p.mean = Image(kDirectionCount, kDirectionCount, 3);
    for (int view = 0; view < kDirectionCount; ++view)
        for (int light = 0; light < kDirectionCount; ++light) {
            p.mean.at(light, view, 0) = 0.3f + 0.4f * unit(rng);
            p.mean.at(light, view, 1) = 0.1f * (unit(rng) - 0.5f);
            p.mean.at(light, view, 2) = 0.1f * (unit(rng) - 0.5f);
        }
    if (o.fit) {
        MeanFit fit;
        fit.ka = {0.05f, 0.0f, 0.01f};
        fit.kd = {0.4f, 0.02f, -0.01f};
        fit.ks = {0.3f, 0.0f, 0.0f};
        fit.shininess = 20.0f;
        p.mean_fit = fit;
    }

    addDirectionParts(p, o.depth, o.tiled);

    // A smooth field (a few cosines), periodic when tiled.
    Image height(o.height_size, o.height_size, 1);
    for (int j = 0; j < o.height_size; ++j)
        for (int i = 0; i < o.height_size; ++i) {
            const float u = float(i) / float(o.tiled ? o.height_size : o.height_size - 1);
            const float v = float(j) / float(o.tiled ? o.height_size : o.height_size - 1);
            height.at(i, j) =
                0.5f + 0.25f * std::cos(2.0f * 3.14159265f * u) * std::cos(4.0f * 3.14159265f * v) +
                0.2f * std::sin(2.0f * 3.14159265f * (u + v));
        }
    p.relief = buildReliefMap(height, o.depth, o.tiled).texels;
    p.ambient = Image(1, 1, 3, 0.01f);
    p.diffuse = Image(1, 1, 4, 0.5f);
    p.specular = Image(1, 1, 4, 0.2f);
    p.specular.at(0, 0, 3) = 30.0f;
    return p;
}

}  // namespace btf::test
