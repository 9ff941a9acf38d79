// The horizon walk (synth/horizon.h) decides shadow tests only as the ray would: the raw BTF
// traced with it is bit-identical to the one traced with a ray for every test, on the
// default scene, solid objects, V-grooves (walled and tiled), random tiled heights and with
// interreflection; and it does decide tests, both ways, so the comparison is not vacuous.
#include "synth/horizon.h"
#include "core/scene.h"
#include "synth/trace.h"
#include "test_util.h"
#include "trace_test_util.h"

#include <gtest/gtest.h>

#include <cstring>

namespace btf {
namespace {

struct Pair {
    RawBtf with, without;
    TraceStats with_stats, without_stats;
};

Pair traceBoth(const Scene& scene, std::vector<int> views = {}) {
    const Tracer tracer(scene);
    Pair p;
    p.with = tracer.traceBtf({false, views, nullptr, true}, &p.with_stats);
    p.without = tracer.traceBtf({false, views, nullptr, false}, &p.without_stats);
    return p;
}

void expectIdentical(const Pair& p, const char* what) {
    ASSERT_EQ(p.with.rgb.size(), p.without.rgb.size());
    EXPECT_EQ(
        0, std::memcmp(p.with.rgb.data(), p.without.rgb.data(), p.with.rgb.size() * sizeof(float)))
        << what << ": images differ";
    EXPECT_EQ(0, std::memcmp(p.with.mask.data(), p.without.mask.data(),
                             p.with.mask.size() * sizeof(float)))
        << what << ": masks differ";
    // Every test the bounds decided is one ray fewer, and nothing else changes.
    EXPECT_EQ(p.without_stats.horizon_decisions, 0u) << what;
    EXPECT_EQ(p.with_stats.shadow_rays + p.with_stats.horizon_decisions,
              p.without_stats.shadow_rays)
        << what;
    EXPECT_EQ(p.with_stats.reflectance_evaluations, p.without_stats.reflectance_evaluations)
        << what;
    EXPECT_GT(p.with_stats.horizon_decisions, 0u) << what << ": the bounds decided nothing";
}

TEST(Horizon, StonesAreBitIdentical) {
    // The default scene on a smaller field and images, so that brute force stays quick.
    const Scene s = loadScene(test::sourcePath("scenes/stones.json"),
                              {"height.size=128", "btf.resolution=16", "btf.spp=4"});
    expectIdentical(traceBoth(s), "stones");
}

TEST(Horizon, ObjectsAreBitIdentical) {
    // Vertical walls and hard shadows: the near-field bound meets cliff faces.
    const Scene s = loadScene(test::sourcePath("scenes/objects.json"),
                              {"height.size=128", "btf.resolution=16", "btf.spp=2"});
    expectIdentical(traceBoth(s), "objects");
}

TEST(Horizon, VGroovesAreBitIdentical) {
    for (const bool tiled : {false, true}) {
        Scene s = test::basicScene(test::vGrooves(4, 8, tiled, 9), 0.25f, tiled, 16, 2);
        expectIdentical(traceBoth(s), tiled ? "tiled V-grooves" : "walled V-grooves");
    }
}

TEST(Horizon, RandomTiledHeightsAreBitIdentical) {
    // Rough and periodic: bounds wrap around the tile, rays cross tiles.
    Scene s = test::basicScene(test::randomHeights(24, 20, 5), 0.05f, true, 16, 1);
    expectIdentical(traceBoth(s), "random tiled");
}

TEST(Horizon, InterreflectionIsBitIdentical) {
    // Next-event estimation at bounce vertices uses the same bounds.
    Scene s = loadScene(test::sourcePath("scenes/stones.json"),
                        {"height.size=64", "btf.resolution=8", "btf.spp=1",
                         "interreflection.bounces=1", "interreflection.samples=2"});
    expectIdentical(traceBoth(s, {0, 7, 30, 60}), "stones with one bounce");
}

TEST(Horizon, DecidesStraightUpBelowTheHorizonAndAWall) {
    // A step: heights 0 for u < 1/2, 1 beyond (depth 0.5), on a walled block.
    Image height(9, 3, 1);
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 9; ++i) height.at(i, j) = i >= 5 ? 1.0f : 0.0f;
    const HeightFieldMesh mesh(height, 0.5f, false);
    const float lift = 1e-4f;
    const glm::vec3 lights[4] = {{0.0f, 0.0f, 1.0f},
                                 {1.0f, 0.0f, 0.0f},
                                 glm::normalize(glm::vec3(1.0f, 0.0f, 0.2f)),
                                 glm::normalize(glm::vec3(-1.0f, 0.0f, 0.2f))};
    const HorizonBounds bounds(mesh, lights, 4, lift);
    using Shadow = HorizonBounds::Shadow;
    const glm::vec3 low(0.2f, 0.5f, lift);              // on the low floor, the step toward +u
    EXPECT_EQ(bounds.test(low, 0), Shadow::InView);     // nothing above a height field
    EXPECT_EQ(bounds.test(low, 1), Shadow::Undecided);  // on the horizon: the ray's call
    EXPECT_EQ(bounds.test(low, 2), Shadow::Occluded);   // the step's face is in the way
    EXPECT_EQ(bounds.test(low, 3), Shadow::InView);     // away from the step, off the block
    // Brute force agrees where the walk decided.
    EXPECT_TRUE(mesh.occluded(low, lights[2], 0.0f, 1e30f));
    EXPECT_FALSE(mesh.occluded(low, lights[3], 0.0f, 1e30f));
}

}  // namespace
}  // namespace btf
