// The horizon table and walk (synth/horizon.h) decide shadow tests only as the ray would:
// the raw BTF traced with them is bit-identical to the one traced with a ray for every test,
// on the default scene, solid objects, V-grooves (walled and tiled), random tiled heights and
// with interreflection; they do decide tests, both ways, so the comparison is not vacuous;
// and a table built with too small a profile box disagrees with the rays, so the comparison
// can catch a table that is not conservative.
#include "synth/horizon.h"
#include "core/directions.h"
#include "core/scene.h"
#include "synth/rng.h"
#include "synth/trace.h"
#include "test_util.h"
#include "trace_test_util.h"

#include <gtest/gtest.h>

#include <cstdio>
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
    // The table where the field has one, the walk elsewhere.
    p.with = tracer.traceBtf({false, views, nullptr, true, true}, &p.with_stats);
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
    EXPECT_EQ(bounds.walk(low, 0), Shadow::InView);     // nothing above a height field
    EXPECT_EQ(bounds.walk(low, 1), Shadow::Undecided);  // on the horizon: the ray's call
    EXPECT_EQ(bounds.walk(low, 2), Shadow::Occluded);   // the step's face is in the way
    EXPECT_EQ(bounds.walk(low, 3), Shadow::InView);     // away from the step, off the block
    // The table (2 rows: no profile box fits inside the block, so it never finds a point
    // below the surface) decides the open side and leaves the rest undecided.
    ASSERT_TRUE(bounds.hasTable());
    EXPECT_EQ(bounds.test(low, 0), Shadow::InView);
    EXPECT_EQ(bounds.test(low, 1), Shadow::Undecided);
    EXPECT_EQ(bounds.test(low, 3), Shadow::InView);
    EXPECT_NE(bounds.test(low, 2), Shadow::InView);
    // Brute force agrees where the walk decided.
    EXPECT_TRUE(mesh.occluded(low, lights[2], 0.0f, 1e30f));
    EXPECT_FALSE(mesh.occluded(low, lights[3], 0.0f, 1e30f));
}

// Decisions of the table (with or without its near walk) against Embree rays from random
// points lifted off the stones field toward the 81 lights: {tests decided, decisions the ray
// contradicts}.
std::vector<glm::vec3> setLights() {
    std::vector<glm::vec3> lights;
    for (int l = 0; l < kDirectionCount; ++l) lights.push_back(direction(l).vector());
    return lights;
}

// per_light, if given: each light's decided tests. shortened, if given: the tests are asked
// as the tracer asks them (walking the stretch the table leaves undecided), and it counts
// the rays that then start past the origin; each must report what the whole ray does.
std::pair<int, int> tableAgainstRays(const HorizonOptions& options, bool near_walk = true,
                                     const std::vector<glm::vec3>& lights = setLights(),
                                     std::vector<int>* per_light = nullptr,
                                     int* shortened = nullptr) {
    if (per_light) per_light->assign(lights.size(), 0);
    const Scene s = loadScene(test::sourcePath("scenes/stones.json"), {"height.size=128"});
    const HeightFieldMesh mesh(s.height, s.depth, false);
    const float lift = 2e-5f * (1.0f + s.depth);  // the tracer's (glsl::rayLift)
    const HorizonBounds bounds(mesh, lights.data(), int(lights.size()), lift, options);
    EXPECT_TRUE(bounds.hasTable());
    Rng rng(3, 0, 0, 0, 0);
    int decided = 0, wrong = 0;
    for (int n = 0; n < 4000; ++n) {
        const float u = rng.uniform(), v = rng.uniform();
        const glm::vec3 origin(u, v, mesh.surfaceHeight(u, v) + lift);
        for (int l = 0; l < int(lights.size()); ++l) {
            float tnear = 0.0f;
            const HorizonBounds::Shadow d = bounds.test(bounds.record(origin), origin, l, near_walk,
                                                        shortened ? &tnear : nullptr);
            const bool occluded = mesh.occluded(origin, lights[size_t(l)], 0.0f, 1e30f);
            if (d == HorizonBounds::Shadow::Undecided) {
                if (tnear == 0.0f) continue;
                ++*shortened;
                if (mesh.occluded(origin, lights[size_t(l)], tnear, 1e30f) != occluded) ++wrong;
                continue;
            }
            ++decided;
            if (per_light) ++(*per_light)[size_t(l)];
            if (occluded != (d == HorizonBounds::Shadow::Occluded)) ++wrong;
        }
    }
    return {decided, wrong};
}

TEST(Horizon, TableAgreesWithRaysAndABrokenTableDoesNot) {
    const auto [decided, wrong] = tableAgainstRays({});
    EXPECT_EQ(wrong, 0);
    // Not vacuous: a tenth of the 4000 x 81 pairs at least (nearly a fifth are decided here;
    // many of the rest face away from their light, which the tracer never asks, and a 128^2
    // field is coarse against the profile boxes).
    EXPECT_GT(decided, 4000 * 81 / 10);
    // Profile boxes of the sample's own cell only miss ray positions up to a cell and a half
    // off the line: the table then claims views that the ray finds blocked (from a near
    // distance of one step, where the profile decides most).
    HorizonOptions broken;
    broken.box_cells = 0;
    broken.near_steps = 1;
    EXPECT_GT(tableAgainstRays(broken).second, 0);
}

TEST(Horizon, AnAzimuthWithMoreLightsThanOneSweepAgreesWithRays) {
    // A sweep decides up to 8 lights of an azimuth at a time (horizon.cpp, kSweepLights); the
    // direction sets hold at most 7 per azimuth. 20 lights at 30 degrees of azimuth, from 2
    // to 78 degrees of elevation, take three sweeps; lights of other azimuths share their
    // table bytes.
    std::vector<glm::vec3> lights = setLights();
    for (int k = 0; k < 20; ++k) {
        const float elevation = glm::radians(2.0f + 4.0f * float(k));
        const float azimuth = glm::radians(30.0f);
        lights.push_back({std::cos(elevation) * std::cos(azimuth),
                          std::cos(elevation) * std::sin(azimuth), std::sin(elevation)});
    }
    std::vector<int> per_light;
    const auto [decided, wrong] = tableAgainstRays({}, true, lights, &per_light);
    EXPECT_EQ(wrong, 0);
    // Not vacuous, for every sweep: each of the 20 is decided at 2155 to 4000 of the 4000
    // points (the fewest at 10 degrees, all from 70 on); the floor is a tenth, so a sweep
    // that left its lights undecided would fail here.
    for (int k = 0; k < 20; ++k)
        EXPECT_GT(per_light[size_t(kDirectionCount + k)], 4000 / 10) << "light " << k;
    EXPECT_GT(decided, 4000 * int(lights.size()) / 10);
}

TEST(Horizon, TheWalkOfUndecidedTestsAndTheRaysPastItAgreeWithWholeRays) {
    const auto [table_walk, table_walk_wrong] = tableAgainstRays({}, true);
    int shortened = 0;
    const auto [decided, wrong] = tableAgainstRays({}, true, setLights(), nullptr, &shortened);
    EXPECT_EQ(table_walk_wrong, 0);
    EXPECT_EQ(wrong, 0);
    // Not vacuous: the walk decides tests the table left open (on this field the table and
    // near walk decide 200 K of the 324 K pairs, with the walk 323.7 K; a tenth of the pairs
    // is the floor), and rays start past the stretch it cleared (49 here, of 316 left open).
    EXPECT_GT(decided, table_walk + 4000 * 81 / 10);
    EXPECT_GT(shortened, 0);
}

TEST(Horizon, ALightInViewByTheHorizonMeansItsAzimuthsHigherLightsAreToo) {
    // The tracer passes a decision in view (by the margin) on to the higher lights of its
    // azimuth (HorizonBounds::sharedAzimuth): their rays must agree, on the stones field
    // and on walled V-grooves (whose faces are steeper).
    const std::vector<glm::vec3> lights = setLights();
    for (const bool grooves : {false, true}) {
        const Scene s =
            grooves ? test::basicScene(test::vGrooves(4, 8, false, 9), 0.25f, false, 16, 2)
                    : loadScene(test::sourcePath("scenes/stones.json"), {"height.size=128"});
        const HeightFieldMesh mesh(s.height, s.depth, false);
        const float lift = 2e-5f * (1.0f + s.depth);  // the tracer's (glsl::rayLift)
        const HorizonBounds bounds(mesh, lights.data(), int(lights.size()), lift);
        Rng rng(4, 0, 0, 0, 0);
        int passed = 0, wrong = 0;
        for (int n = 0; n < 2000; ++n) {
            const float u = rng.uniform(), v = rng.uniform();
            const glm::vec3 origin(u, v, mesh.surfaceHeight(u, v) + lift);
            for (int low = 0; low < int(lights.size()); ++low) {
                const int a = bounds.sharedAzimuth(low);
                float tnear = 0.0f;
                if (a < 0 || bounds.test(bounds.record(origin), origin, low, true, &tnear) !=
                                 HorizonBounds::Shadow::InView)
                    continue;
                for (int high = 0; high < int(lights.size()); ++high) {
                    if (bounds.sharedAzimuth(high) != a ||
                        !(bounds.slope(high) > bounds.slope(low)))
                        continue;
                    ++passed;
                    if (mesh.occluded(origin, lights[size_t(high)], 0.0f, 1e30f)) ++wrong;
                }
            }
        }
        EXPECT_EQ(wrong, 0) << (grooves ? "V-grooves" : "stones");
        // Not vacuous: 38 K decisions passed on, on each field here (a tenth is the floor;
        // passed on the other way, to lower lights, 34 K and 45 K of them would be wrong).
        EXPECT_GT(passed, 3800) << (grooves ? "V-grooves" : "stones");
    }
}

TEST(Horizon, NearWalkDecidesMoreAndStillAgreesWithRays) {
    const auto [table_only, table_wrong] = tableAgainstRays({}, false);
    const auto [with_walk, walk_wrong] = tableAgainstRays({}, true);
    EXPECT_EQ(table_wrong, 0);
    EXPECT_EQ(walk_wrong, 0);
    // The walk adds decisions where the table found the far profile clear (not vacuous: on
    // this field it adds 141 K of the 324 K pairs to the table's 59 K; a tenth is the floor).
    EXPECT_GT(with_walk, table_only + 4000 * 81 / 10);
    // A near distance of one step leaves the walk nearly nothing to do and the profile bound
    // the most to decide: the walk's range must still cover what the far bound does not (a
    // range of a fifth of a step makes the default options' pairs disagree with the rays).
    HorizonOptions short_near;
    short_near.near_steps = 1;
    EXPECT_EQ(tableAgainstRays(short_near, true).second, 0);
}

}  // namespace
}  // namespace btf
