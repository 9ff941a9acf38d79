// Environment light (core/environment.h): the light.environment slot and its refusals, the
// Preetham sky, the map lookup with rotation, and the discretization onto the 81 directions.
#include "core/environment.h"

#include "core/error.h"
#include "core/math.h"
#include "core/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace btf {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json sceneWith(const json& light) {
    return json{{"version", 1}, {"light", light}};
}

void expectRefused(const json& light, const std::string& part, const fs::path& dir = {}) {
    const std::string message = test::errorOf([&] { sceneFromJson(sceneWith(light), dir); });
    ASSERT_FALSE(message.empty()) << "accepted: " << light.dump();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

glm::vec3 dirOf(float theta_deg, float phi_deg) {
    const float t = radians(theta_deg), p = radians(phi_deg);
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

TEST(Environment, SceneWithoutEnvironmentKeepsItsJson) {
    const Scene s = sceneFromJson(json{{"version", 1}}, {});
    EXPECT_EQ(s.environment, nullptr);
    // Only the intensity: a scene without an environment writes what it always wrote.
    EXPECT_EQ(s.json["light"], (json{{"intensity", 1.0}}));
}

TEST(Environment, ValueSlot) {
    const Scene s = sceneFromJson(
        sceneWith({{"environment", {{"value", {0.5, 1.0, 2.0}}}}, {"rotation", 30}}), {});
    ASSERT_NE(s.environment, nullptr);
    EXPECT_TRUE(s.environment->uniform());
    EXPECT_EQ(s.environment->radiance(dirOf(40, 10)), glm::vec3(0.5f, 1.0f, 2.0f));
    EXPECT_EQ(s.environment->radiance(dirOf(100, 10)), glm::vec3(0.0f));  // the ground
    EXPECT_NEAR(s.environment->rotation(), radians(30.0f), 1e-7f);
    EXPECT_EQ(s.environment_samples, 64);
    EXPECT_EQ(s.json["light"]["environment"]["value"], json::array({0.5, 1.0, 2.0}));
    // a bare number or array is a value
    const Scene grey = sceneFromJson(sceneWith({{"environment", 0.25}}), {});
    EXPECT_EQ(grey.environment->radiance(dirOf(10, 0)), glm::vec3(0.25f));
}

TEST(Environment, Refusals) {
    expectRefused({{"rotation", 10}}, "light.rotation: needs light.environment");
    expectRefused({{"samples", 10}}, "light.samples: needs light.environment");
    expectRefused({{"environment", {{"value", -1}}}}, "light.environment.value");
    expectRefused({{"environment", {{"value", 1}, {"file", "x.exr"}}}}, "exactly one of");
    expectRefused({{"environment", {{"generator", "sky"}, {"colour", 1}}}}, "unknown key");
    expectRefused({{"environment", {{"generator", "clouds"}}}}, "'clouds' is not one of sky");
    expectRefused({{"environment", {{"generator", "sky"}, {"turbidity", 1}}}}, "turbidity");
    expectRefused({{"environment", {{"generator", "sky"}, {"sun", {95, 0}}}}}, "sun");
    expectRefused({{"environment", {{"generator", "sky"}, {"size", {100, 100}}}}},
                  "latitude-longitude");
    expectRefused({{"environment", {{"value", 1}, {"turbidity", 3}}}}, "only the \"sky\"");
    expectRefused({{"environment", 1}, {"samples", 0}}, "light.samples");
    expectRefused({{"environment", {{"file", "missing.exr"}}}}, "missing.exr");
}

TEST(Environment, FileSlotChecksSizeAndTexels) {
    const fs::path dir = test::tempDir("env");
    Image good(8, 4, 3, 0.5f);
    good.at(3, 1, 1) = 2.0f;
    writeImage(dir / "good.exr", good);
    const Scene s = sceneFromJson(sceneWith({{"environment", {{"file", "good.exr"}}}}), dir);
    ASSERT_NE(s.environment, nullptr);
    EXPECT_FALSE(s.environment->uniform());
    // texel (3, 1): phi in [135, 180) degrees, theta in [45, 90)
    EXPECT_EQ(s.environment->radiance(dirOf(60, 150)).y, 2.0f);
    EXPECT_EQ(s.environment->radiance(dirOf(60, 100)).y, 0.5f);
    EXPECT_TRUE(fs::path(s.json["light"]["environment"]["file"].get<std::string>()).is_absolute());

    writeImage(dir / "square.exr", Image(4, 4, 3, 1.0f));
    expectRefused({{"environment", {{"file", "square.exr"}}}}, "not a latitude-longitude map", dir);
    Image nan_map(8, 4, 3, 1.0f);
    nan_map.at(2, 1, 0) = std::numeric_limits<float>::quiet_NaN();
    writeImage(dir / "nan.exr", nan_map);
    expectRefused({{"environment", {{"file", "nan.exr"}}}}, "non-finite radiance at texel (2, 1)",
                  dir);
    Image negative(8, 4, 3, 1.0f);
    negative.at(5, 3, 2) = -1.0f;
    writeImage(dir / "negative.exr", negative);
    expectRefused({{"environment", {{"file", "negative.exr"}}}},
                  "negative radiance at texel (5, 3)", dir);
}

TEST(Environment, RotationTurnsTheSkyAboutZ) {
    Image map(8, 4, 3, 0.0f);
    for (int c = 0; c < 3; ++c) map.at(0, 1, c) = 1.0f;  // phi in [0, 45) degrees
    const Environment e(map, 0.0f, "test");
    const Environment r = e.rotated(radians(90.0f));
    EXPECT_EQ(e.radiance(dirOf(60, 20)).x, 1.0f);
    EXPECT_EQ(r.radiance(dirOf(60, 20)).x, 0.0f);
    EXPECT_EQ(r.radiance(dirOf(60, 110)).x, 1.0f);
    EXPECT_GT(r.pdf(dirOf(60, 110)), 0.0f);
    EXPECT_EQ(r.pdf(dirOf(60, 20)), 0.0f);
}

TEST(Environment, PreethamSkyIsBrightestAroundTheSun) {
    SkyParameters sky;
    sky.sun_theta = radians(50.0f);
    sky.sun_phi = radians(90.0f);
    sky.turbidity = 3.0f;
    const Image map = skyMap(sky);
    const Environment e(map, 0.0f, "sky");
    // the map is scaled so the horizontal irradiance has luminance `irradiance`
    const glm::vec3 eh = e.horizontalIrradiance();
    EXPECT_NEAR(0.2126f * eh.x + 0.7152f * eh.y + 0.0722f * eh.z, 1.0f, 1e-4f);
    const glm::vec3 near_sun = e.radiance(dirOf(52, 92));
    const glm::vec3 opposite = e.radiance(dirOf(50, 270));
    EXPECT_GT(near_sun.y, 3.0f * opposite.y);
    // clear sky is blue away from the sun
    EXPECT_GT(opposite.z, opposite.x);
    // turbidity whitens and flattens it: less contrast between the sun's side and the far side
    sky.turbidity = 9.0f;
    const Environment hazy(skyMap(sky), 0.0f, "sky");
    EXPECT_LT(hazy.radiance(dirOf(52, 92)).y / hazy.radiance(dirOf(50, 270)).y,
              near_sun.y / opposite.y);
}

TEST(Environment, DirectionIrradianceSumsToTheHemisphere) {
    const Environment uniform = Environment::fromValue(glm::vec3(1.0f, 2.0f, 0.5f));
    const DirectionIrradiance e = directionIrradiance(uniform);
    glm::dvec3 sum(0.0);
    for (const glm::vec3& x : e) {
        EXPECT_GE(std::min({x.x, x.y, x.z}), 0.0f);
        sum += glm::dvec3(x);
    }
    // the hat functions sum to 1 and the cells' solid angles to 2 pi; float sums: 1e-5
    EXPECT_NEAR(sum.x, 2.0 * kPi, 2e-5 * 2.0 * kPi);
    EXPECT_NEAR(sum.y, 4.0 * kPi, 2e-5 * 4.0 * kPi);
    // a uniform sky's weights do not depend on its rotation
    const DirectionIrradiance turned = directionIrradiance(uniform.rotated(1.0f));
    for (int i = 0; i < kDirectionCount; ++i) EXPECT_EQ(turned[size_t(i)], e[size_t(i)]);
}

TEST(Environment, DirectionIrradianceFollowsABrightPatch) {
    // One bright texel straddling direction 7 (theta 17.. the first ring is 17 degrees) goes to
    // the directions around it: almost all of its light lands on the three nearest.
    Image map(64, 32, 3, 0.0f);
    const int i = 0, j = 3;  // theta in [16.9, 22.5), phi in [0, 5.6) degrees
    for (int c = 0; c < 3; ++c) map.at(i, j, c) = 100.0f;
    const Environment e(map, 0.0f, "patch");
    const DirectionIrradiance w = directionIrradiance(e);
    const float theta = kPi * 3.5f / 32.0f, phi = 2.0f * kPi * 0.5f / 64.0f;
    const DirectionTriple t = nearestThree(theta, phi);
    double near = 0.0, total = 0.0;
    for (int k = 0; k < kDirectionCount; ++k) total += w[size_t(k)].x;
    for (int k = 0; k < 3; ++k) near += w[size_t(t.index[size_t(k)])].x;
    // exact: the texel's light x its solid angle, which the quadrature cells tile exactly
    const double solid =
        (std::cos(kPi * 3.0 / 32.0) - std::cos(kPi * 4.0 / 32.0)) * 2.0 * kPi / 64.0;
    EXPECT_NEAR(total, 100.0 * solid, 1e-3 * 100.0 * solid);
    // the texel spans 5.6 degrees: hat weights of directions beyond the triangle stay small
    EXPECT_GT(near, 0.8 * total);
}

}  // namespace
}  // namespace btf
