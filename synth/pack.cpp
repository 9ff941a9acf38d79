#include "synth/pack.h"

#include "core/directions.h"
#include "core/error.h"
#include "core/projection.h"
#include "core/relief_map.h"

#include <tbb/parallel_for.h>

#include <string>

namespace btf {
namespace {

const char* diffuseName(DiffuseModel model) {
    switch (model) {
        case DiffuseModel::None:
            return "none";
        case DiffuseModel::Lambert:
            return "lambert";
        case DiffuseModel::OrenNayar:
            return "oren-nayar";
    }
    return "lambert";
}

const char* specularName(SpecularModel model) {
    switch (model) {
        case SpecularModel::None:
            return "none";
        case SpecularModel::BlinnPhong:
            return "blinn-phong";
        case SpecularModel::CookTorrance:
            return "cook-torrance";
    }
    return "none";
}

// A texture with `channels` channels: grey replicated to RGB, a missing alpha 0 (the same
// reading of 1- and 3-channel textures as the tracer's).
Image textureChannels(const Image& in, int channels, const std::string& name) {
    if (in.channels == channels) return in;
    if (in.channels != 1 && in.channels != 3 && in.channels != 4)
        throw Error("pack: texture " + name + " has " + std::to_string(in.channels) +
                    " channels, expected 1, 3 or 4");
    Image out(in.width, in.height, channels);
    for (size_t t = 0; t < in.texelCount(); ++t) {
        const float* src = &in.data[t * size_t(in.channels)];
        float* dst = &out.data[t * size_t(channels)];
        for (int c = 0; c < std::min(channels, 3); ++c) dst[c] = in.channels == 1 ? src[0] : src[c];
        if (channels == 4) dst[3] = in.channels == 4 ? src[3] : 0.0f;
    }
    return out;
}

}  // namespace

Image packReliefMap(const Scene& scene) {
    // buildReliefMap needs depth > 0. Cone ratios are in height units and do not depend on
    // depth, and the slopes are depth times the height's derivatives, so a flat (depth 0)
    // volume is the depth-1 map with zero slopes, exactly.
    if (scene.depth > 0.0f) return buildReliefMap(scene.height, scene.depth, scene.tiled).texels;
    Image texels = buildReliefMap(scene.height, 1.0f, scene.tiled).texels;
    for (size_t t = 0; t < texels.texelCount(); ++t) {
        texels.data[t * kReliefChannels + kReliefSlopeU] = 0.0f;
        texels.data[t * kReliefChannels + kReliefSlopeV] = 0.0f;
    }
    return texels;
}

Package packBtf(const CompressedBtf& btf, const Scene& scene, const Image* relief) {
    Package p;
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
    info.scene_json = scene.json.is_null() ? "{}" : scene.json.dump();
    info.seed = scene.btf.seed;
    info.depth = scene.depth;
    info.tiled = scene.tiled;
    info.shadows = scene.shadows;
    info.light_intensity = scene.light_intensity;
    info.diffuse_model = diffuseName(scene.diffuse_model);
    info.specular_model = specularName(scene.specular_model);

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

    p.relief = relief ? *relief : packReliefMap(scene);
    p.ambient = textureChannels(scene.ambient.image, 3, "ambient");
    p.diffuse = textureChannels(scene.diffuse.image, 4, "diffuse");
    p.specular = textureChannels(scene.specular.image, 4, "specular");
    return p;
}

}  // namespace btf
