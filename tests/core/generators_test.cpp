// Procedural generators (core/generators.h): deterministic, in range, any size, periodic
// when tiled, and each thesis surface showing what the thesis used it for (section 5.2).
#include "core/generators.h"

#include "core/error.h"
#include "core/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace btf {
namespace {

using nlohmann::json;

// A height map for the generators that colour one.
Image stonesHeight(int w, int h, bool tiled = false) {
    return generateTexture("stones", {{"seed", 7}}, w, h, tiled);
}

Image run(const GeneratorInfo& info, const json& params, int w, int h, bool tiled = false) {
    const Image height = stonesHeight(w, h, tiled);
    return generateTexture(info.name, params, w, h, tiled, info.needs_height ? &height : nullptr);
}

bool hasSeed(const GeneratorInfo& info) {
    for (const auto& p : info.params)
        if (p.name == "seed") return true;
    return false;
}

TEST(Generators, ListIsDocumentedAndNamesAreUnique) {
    std::set<std::string> names;
    for (const auto& info : generatorList()) {
        EXPECT_TRUE(names.insert(info.name).second) << info.name;
        EXPECT_FALSE(info.doc.empty()) << info.name;
        EXPECT_TRUE(info.channels == 1 || info.channels == 3 || info.channels == 4);
        for (const auto& p : info.params) EXPECT_FALSE(p.doc.empty()) << info.name << "." << p.name;
        EXPECT_EQ(findGenerator(info.name), &info);
    }
    for (const char* name :
         {"plane", "vgroove", "stones", "stones-albedo", "islands", "islands-albedo",
          "islands-specular", "objects", "wood", "text", "text-albedo"})
        EXPECT_TRUE(names.count(name)) << name;
    EXPECT_EQ(findGenerator("nope"), nullptr);
}

TEST(Generators, DeterministicInRangeAndAnySize) {
    for (const auto& info : generatorList()) {
        SCOPED_TRACE(info.name);
        // An odd, non-square size: nothing may assume powers of two or squares.
        const Image a = run(info, json::object(), 37, 23);
        const Image b = run(info, json::object(), 37, 23);
        ASSERT_EQ(a.width, 37);
        ASSERT_EQ(a.height, 23);
        ASSERT_EQ(a.channels, info.channels);
        EXPECT_EQ(a.data, b.data);
        EXPECT_EQ(findNonFinite(a), -1);
        for (size_t i = 0; i < a.data.size(); ++i) {
            if (info.channels == 1) {
                ASSERT_TRUE(a.data[i] >= 0.0f && a.data[i] <= 1.0f) << i << " " << a.data[i];
            } else {
                ASSERT_GE(a.data[i], 0.0f) << i;
            }
        }
        if (hasSeed(info)) {
            const Image c = run(info, {{"seed", 12345}}, 37, 23);
            EXPECT_NE(a.data, c.data) << "the seed changes nothing";
        }
        // Tiny sizes work too.
        EXPECT_EQ(run(info, json::object(), 1, 1).data.size(), size_t(info.channels));
    }
}

TEST(Generators, PeriodicGeneratorsWrapWhenTiled) {
    // A tiled W x W grid has texels at u = i / W; the untiled (W + 1) grid has the same u
    // for i <= W plus u = 1. Equal texels, and sample W equal to sample 0, mean the pattern
    // has period 1 and the tiles join without a seam.
    const int w = 48;
    for (const char* name : {"stones", "noise", "vgroove", "islands", "wood"}) {
        SCOPED_TRACE(name);
        const GeneratorInfo& info = *findGenerator(name);
        const json params = std::string(name) == "wood" ? json{{"rings", 6}} : json::object();
        const Image tiled = run(info, params, w, w, true);
        const Image open = run(info, params, w + 1, w + 1, false);
        for (int c = 0; c < info.channels; ++c)
            for (int j = 0; j <= w; ++j)
                for (int i = 0; i <= w; ++i) {
                    // The same u, v doubles through the same arithmetic: bit-equal.
                    if (i < w && j < w) {
                        ASSERT_EQ(tiled.at(i, j, c), open.at(i, j, c)) << i << "," << j;
                    }
                    // u + 1 instead of u changes lattice arithmetic slightly (e.g. floor
                    // of u * period): equal up to float rounding of values in [0, 1].
                    ASSERT_NEAR(open.at(i, j, c), open.at(i % w, j % w, c), 1e-5f) << i << "," << j;
                }
    }
}

TEST(Generators, ParametersAreChecked) {
    const GeneratorInfo& stones = *findGenerator("stones");
    const json full = completeGeneratorParams(stones, {{"seed", 3}}, "height");
    EXPECT_EQ(full.at("seed"), 3);
    EXPECT_EQ(full.at("stones"), 8);
    EXPECT_EQ(full.size(), stones.params.size());
    auto refused = [&](const json& given, const std::string& part) {
        try {
            completeGeneratorParams(stones, given, "height");
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
            return;
        }
        ADD_FAILURE() << "accepted " << given.dump();
    };
    refused({{"gapp", 1}}, "unknown key 'height.gapp'");
    refused({{"gap", "wide"}}, "height.gap");
    refused({{"gap", 0.9}}, "height.gap");
    refused({{"stones", 2.5}}, "height.stones");
    refused({{"seed", -1}}, "height.seed");
    EXPECT_THROW(generateTexture("nope", json::object(), 8, 8), Error);
    EXPECT_THROW(generateTexture("stones-albedo", json::object(), 8, 8), Error);  // no height
}

TEST(Generators, StonesAreRedWithGreenGapsAndNoFlatTops) {
    const int n = 256;
    const Image h = stonesHeight(n, n);
    const Image albedo = generateTexture("stones-albedo", {{"seed", 7}}, n, n, false, &h);
    size_t gap = 0, stone = 0, flat = 0, tall = 0;
    for (int j = 1; j + 1 < n; ++j)
        for (int i = 1; i + 1 < n; ++i) {
            const float* a = albedo.texel(i, j);
            if (h.at(i, j) < 0.15f) {  // moss_level default
                ++gap;
                ASSERT_GT(a[1], a[0]) << "gap not green at " << i << "," << j;
            } else if (h.at(i, j) > 0.25f) {
                ++stone;
                ASSERT_GT(a[0], 1.5f * a[1]) << "stone not red at " << i << "," << j;
            }
            if (h.at(i, j) > 0.3f) {
                ++tall;
                const float d = std::max(
                    {std::abs(h.at(i + 1, j) - h.at(i, j)), std::abs(h.at(i - 1, j) - h.at(i, j)),
                     std::abs(h.at(i, j + 1) - h.at(i, j)), std::abs(h.at(i, j - 1) - h.at(i, j))});
                flat += d < 1e-6f;
            }
        }
    const double total = double(n - 2) * double(n - 2);
    // Gaps visible from above but a minority (the thesis: green gaps hidden at grazing
    // angles); bounds loose enough for any seed's layout.
    EXPECT_GT(double(gap) / total, 0.05);
    EXPECT_LT(double(gap) / total, 0.4);
    EXPECT_GT(double(stone) / total, 0.5);
    // "The depth map has no flat regions": plateaus would be exact ties with neighbours.
    EXPECT_LT(double(flat) / double(tall), 0.01);
}

TEST(Generators, IslandsHaveFlatWaterAndConsistentMaps) {
    const int n = 256;
    const Image h = generateTexture("islands", {{"seed", 3}}, n, n);
    const Image albedo = generateTexture("islands-albedo", {{"seed", 3}}, n, n, false, &h);
    const Image spec = generateTexture("islands-specular", json::object(), n, n, false, &h);
    size_t water = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const bool wet = h.at(i, j) == 0.0f;
            water += wet;
            const float* a = albedo.texel(i, j);
            const float* s = spec.texel(i, j);
            if (wet) {
                ASSERT_GT(a[2], a[0]);  // bluish
                ASSERT_EQ(a[3], 0.0f);  // smooth: sigma 0
                ASSERT_EQ(s[0], 0.5f);  // glossy water (water_ks default)
                ASSERT_EQ(s[3], 100.0f);
            } else {
                ASSERT_FLOAT_EQ(a[3], 0.5f);  // rough land (sigma_land default)
                ASSERT_EQ(s[0], 0.0f);
            }
        }
    for (int k = 0; k < n; ++k) {  // the sea surrounds the land
        EXPECT_EQ(h.at(k, 0), 0.0f);
        EXPECT_EQ(h.at(0, k), 0.0f);
        EXPECT_EQ(h.at(k, n - 1), 0.0f);
        EXPECT_EQ(h.at(n - 1, k), 0.0f);
    }
    const double fraction = double(water) / double(n * n);
    EXPECT_GT(fraction, 0.4);   // mostly flat, specular ocean (thesis 5.3.2)
    EXPECT_LT(fraction, 0.95);  // and some land
}

TEST(Generators, ObjectsStandOnAFlatPlaneWithVerticalWalls) {
    const int n = 256;
    const Image h = generateTexture("objects", {{"seed", 5}}, n, n);
    size_t plane = 0;
    float max_step = 0.0f;
    std::set<float> plateaus;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            plane += h.at(i, j) == 0.0f;
            if (i + 1 < n) max_step = std::max(max_step, std::abs(h.at(i + 1, j) - h.at(i, j)));
            if (i + 1 < n && h.at(i, j) > 0.0f && h.at(i + 1, j) == h.at(i, j))
                plateaus.insert(h.at(i, j));
        }
    EXPECT_GT(plane, size_t(n * n / 2));
    EXPECT_GE(max_step, 0.4f);       // a wall: plane to the lowest top (min_height) in one step
    EXPECT_GE(plateaus.size(), 4u);  // flat tops of boxes and cylinders at several heights
}

TEST(Generators, TextIsRaisedAndGrey) {
    const int n = 128;
    const Image h = generateTexture("text", {{"text", "BTF"}}, n, n);
    const Image albedo = generateTexture("text-albedo", json::object(), n, n, false, &h);
    size_t raised = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const float x = h.at(i, j);
            ASSERT_TRUE(x == 0.0f || x == 1.0f);
            raised += x == 1.0f;
            const float* a = albedo.texel(i, j);
            ASSERT_EQ(a[0], a[1]);  // grey: no Cb / Cr
            ASSERT_EQ(a[1], a[2]);
            ASSERT_FLOAT_EQ(a[0], x == 1.0f ? 0.85f : 0.35f);
        }
    EXPECT_GT(raised, size_t(n * n / 20));
    EXPECT_LT(raised, size_t(n * n / 2));
    // Different text, different relief; unknown characters are refused.
    EXPECT_NE(generateTexture("text", {{"text", "ROUGH"}}, n, n).data, h.data);
    EXPECT_THROW(generateTexture("text", {{"text", "~"}}, n, n), Error);
}

TEST(Generators, VGroovesHaveTheDocumentedProfile) {
    // 4 grooves on 65 samples: u = i / 64, ridges every 16 samples, valleys between.
    const Image h = generateTexture("vgroove", {{"grooves", 4}}, 65, 9);
    for (int j = 0; j < 9; ++j)
        for (int i = 0; i < 65; ++i) {
            const double t = 4.0 * i / 64.0;
            ASSERT_NEAR(h.at(i, j), std::abs(1.0 - 2.0 * (t - std::floor(t))), 1e-6) << i;
        }
    EXPECT_EQ(h.at(0, 0), 1.0f);
    EXPECT_EQ(h.at(8, 3), 0.0f);
    EXPECT_EQ(h.at(16, 5), 1.0f);
    // The anisotropic scene: parallel grooves, the height depends on u only.
    const Scene s = loadScene(test::sourcePath("scenes/anisotropic.json"));
    for (int j = 1; j < s.height.height; ++j)
        for (int i = 0; i < s.height.width; ++i) ASSERT_EQ(s.height.at(i, j), s.height.at(i, 0));
    // The vgroove scene's walls: atan(2 * depth * grooves) = 45 degrees.
    const Scene v = loadScene(test::sourcePath("scenes/vgroove.json"));
    const double grooves = v.json.at("height").at("grooves").get<double>();
    EXPECT_NEAR(std::atan(2.0 * v.depth * grooves), 0.25 * 3.14159265358979, 1e-6);
}

TEST(Generators, WoodIsASlightTexture) {
    const Image wood = generateTexture("wood", {{"seed", 5}}, 64, 64);
    float lo = 1e9f, hi = 0.0f;
    for (size_t t = 0; t < wood.texelCount(); ++t) {
        const float* a = &wood.data[4 * t];
        ASSERT_GT(a[0], a[1]);  // brown: R > G > B
        ASSERT_GT(a[1], a[2]);
        lo = std::min(lo, a[0]);
        hi = std::max(hi, a[0]);
    }
    EXPECT_GT(hi, lo);         // some texture
    EXPECT_LT(hi / lo, 1.5f);  // but slight (contrast 0.2 plus 4% grain)
}

}  // namespace
}  // namespace btf
