// Scenes built in code for the tracer tests.
#pragma once

#include "core/scene.h"
#include "synth/rng.h"

namespace btf::test {

inline Texture constantTexture(std::initializer_list<float> values) {
    Texture t;
    t.image = Image(1, 1, int(values.size()));
    std::copy(values.begin(), values.end(), t.image.data.begin());
    return t;
}

// A Lambert scene with albedo 0.5, no ambient, shadows on, no interreflection.
inline Scene basicScene(const Image& height, float depth, bool tiled, int resolution, int spp) {
    Scene s;
    s.name = "test";
    s.height = height;
    s.depth = depth;
    s.tiled = tiled;
    s.ambient = constantTexture({0.0f, 0.0f, 0.0f});
    s.diffuse = constantTexture({0.5f, 0.5f, 0.5f, 0.0f});
    s.specular = constantTexture({0.0f, 0.0f, 0.0f, 0.3f});
    s.diffuse_model = DiffuseModel::Lambert;
    s.specular_model = SpecularModel::None;
    s.shadows = true;
    s.bounces = 0;
    s.btf.resolution = resolution;
    s.btf.spp = spp;
    return s;
}

inline Image randomHeights(int w, int h, uint64_t seed, float lo = 0.0f, float hi = 1.0f) {
    Image image(w, h, 1);
    Rng rng(seed, 0, 0, 0, 0);
    for (float& x : image.data) x = lo + (hi - lo) * rng.uniform();
    return image;
}

// V-grooves along u (constant along v): `grooves` periods over the unit square, ridges
// (height 1) at u = g / grooves, bottoms (height 0) half way, `per_groove` cells per groove.
inline Image vGrooves(int grooves, int per_groove, bool tiled, int rows = 2) {
    const int w = tiled ? grooves * per_groove : grooves * per_groove + 1;
    Image image(w, rows, 1);
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < w; ++i) {
            const int m = i % per_groove;  // exact in integers: no rounding at the creases
            image.at(i, j) = float(std::abs(2 * m - per_groove)) / float(per_groove);
        }
    return image;
}

}  // namespace btf::test
