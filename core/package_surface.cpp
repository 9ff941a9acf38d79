#include "core/package_surface.h"

#include "core/directions.h"
#include "core/error.h"
#include "core/log.h"
#include "core/projection.h"
#include "core/relief_map.h"

#include <algorithm>

namespace btf {
Image packageReliefMap(const Scene& scene) {
    // buildReliefMap needs depth > 0 (its tracer divides by it). The slopes are depth times
    // the height's derivatives, so a flat volume is the depth-1 map with zero slopes, exactly.
    if (scene.depth > 0.0f) return buildReliefMap(scene.height, scene.depth, scene.tiled).texels;
    Image texels = buildReliefMap(scene.height, 1.0f, scene.tiled).texels;
    for (size_t t = 0; t < texels.texelCount(); ++t) {
        texels.data[t * kReliefChannels + kReliefSlopeU] = 0.0f;
        texels.data[t * kReliefChannels + kReliefSlopeV] = 0.0f;
    }
    return texels;
}

Image packageTexture(const Image& in, int channels, const std::string& name) {
    if (in.channels == channels) return in;
    if (in.channels != 1 && in.channels != 3 && in.channels != 4)
        throw Error("package: texture " + name + " has " + std::to_string(in.channels) +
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

bool compactStorage(const Scene& scene) {
    return scene.btf.storage == PackageStorage::Compact;
}

void addDirectionParts(Package& p, float depth, bool tiled) {
    const DirectionSet set = p.info.directionSet();
    const Image index = set.buildIndexMap(kIndexMapWidth, kIndexMapHeight);
    p.index = Image(kIndexMapWidth, kIndexMapHeight, 3);
    p.index_weight = Image(kIndexMapWidth, kIndexMapHeight, 3);
    for (size_t t = 0; t < index.texelCount(); ++t)
        for (int c = 0; c < 3; ++c) {
            p.index.data[t * 3 + c] = index.data[t * 6 + c];
            p.index_weight.data[t * 3 + c] = index.data[t * 6 + 3 + c];
        }
    p.projection = Image(2, set.count(), 3);
    for (int view = 0; view < set.count(); ++view) {
        const Direction d = set.direction(view);
        const std::array<float, 6> q = viewProjection(d.theta, d.phi, depth, tiled).parameters();
        for (int i = 0; i < 6; ++i) p.projection.at(i / 3, view, i % 3) = q[size_t(i)];
    }
}

Package surfacePackage(const Scene& scene, const Image* relief) {
    Package p;
    PackageInfo& info = p.info;
    info.resolution = scene.btf.resolution;
    info.level_sizes = pyramidLevelSizes(std::max(scene.btf.resolution, 1));
    info.scene_json = scene.json.is_null() ? "{}" : scene.json.dump();
    info.direction_set = scene.btf.directions.attribute();
    info.seed = scene.btf.seed;
    info.depth = scene.depth;
    info.tiled = scene.tiled;
    info.surface = scene.surface;
    info.shadows = scene.shadows;
    info.light_intensity = scene.light_intensity;
    info.diffuse_model = scene.diffuse_model;
    info.specular_model = scene.specular_model;
    info.base_shape = scene.base;
    info.base_params = scene.base_params.dump();
    p.relief = relief ? *relief : packageReliefMap(scene);
    p.ambient = packageTexture(scene.ambient.image, 3, "ambient");
    p.diffuse = packageTexture(scene.diffuse.image, 4, "diffuse");
    p.specular = packageTexture(scene.specular.image, 4, "specular");
    if (compactStorage(scene)) compactSurfaceParts(p);
    return p;
}

std::string reliefUnavailable(const PackageInfo& info) {
    if (info.surface) return "";
    return "relief is unavailable: the package has no surface (imported from images without "
           "--height)";
}

RenderMode surfaceRenderMode(const PackageInfo& info, RenderMode requested) {
    const std::string why = reliefUnavailable(info);
    if (why.empty() || requested == RenderMode::Btf) return requested;
    if (requested == RenderMode::Relief) throw Error("--mode relief: " + why);
    logWarning("btf-view: " + why + "; rendering BTF mode");
    return RenderMode::Btf;
}

}  // namespace btf
