// The Embree ground truth under an environment (synth/env_trace.h): closed forms (a uniform
// sky on a Lambert plane, a V-groove's view factor), an irradiance check under the Preetham
// sky, the chi-square test of the environment sampler, and the discretized image's assembly.
#include "synth/env_trace.h"

#include "core/error.h"
#include "core/math.h"
#include "sampling_chi2.h"
#include "test_util.h"
#include "trace_test_util.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

namespace btf {
namespace {

using test::basicScene;
using test::chi2Test;

Direction dir(float theta_deg, float phi_deg) {
    return {radians(theta_deg), radians(phi_deg)};
}

Environment testSky(int width = 64) {
    SkyParameters sky;
    sky.sun_theta = radians(40.0f);
    sky.sun_phi = radians(30.0f);
    sky.turbidity = 2.5f;
    sky.width = width;
    sky.height = width / 2;
    return Environment(skyMap(sky), radians(25.0f), "sky");
}

Image flatHeight() {
    return Image(16, 16, 1, 0.0f);
}

TEST(EnvTrace, UniformSkyOnLambertPlaneIsAlbedoTimesRadiance) {
    // height 1: the top of a block of depth 0.1, with side walls
    Scene s = basicScene(Image(16, 16, 1, 1.0f), 0.1f, false, 16, 4);
    s.ambient = test::constantTexture({0.01f, 0.02f, 0.03f});
    s.environment = std::make_shared<Environment>(Environment::fromValue({0.8f, 1.0f, 1.5f}));
    TraceStats stats;
    const Image image = renderEnvironmentImage(s, dir(0, 0), &stats);
    for (size_t t = 0; t < image.texelCount(); ++t) {
        // the closed form, Ta + 0.5 x L, averaged over 4 samples: float rounding only
        EXPECT_FLOAT_EQ(image.data[t * 4 + 0], 0.01f + 0.5f * 0.8f);
        EXPECT_FLOAT_EQ(image.data[t * 4 + 1], 0.02f + 0.5f * 1.0f);
        EXPECT_FLOAT_EQ(image.data[t * 4 + 2], 0.03f + 0.5f * 1.5f);
    }
    // Seen at 60 degrees the block's side wall shows: half its hemisphere is sky.
    const Image side = renderEnvironmentImage(s, dir(60, 0), &stats);
    int wall = 0;
    for (size_t t = 0; t < side.texelCount(); ++t)
        // the mean of 4 equal float samples: 1e-6
        wall += side.data[t * 4 + 3] == 1.0f &&
                std::abs(side.data[t * 4 + 1] - (0.02f + 0.25f * 1.0f)) < 1e-6f;
    EXPECT_GE(wall, 16);  // two columns of the 16 x 16 image
    // the closed form: no environment draws and no shadow rays
    EXPECT_EQ(stats.shadow_rays, 0u);
    EXPECT_EQ(stats.light_evaluations, 0u);
}

TEST(EnvTrace, LambertPlaneUnderTheSkyReflectsItsIrradiance) {
    Scene s = basicScene(flatHeight(), 0.1f, true, 16, 1);
    s.environment = std::make_shared<Environment>(testSky());
    s.environment_samples = 64;
    TraceStats stats;
    const Image image = renderEnvironmentImage(s, dir(0, 0), &stats);
    const glm::vec3 expected = 0.5f / kPi * s.environment->horizontalIrradiance();
    // Each pixel is an independent estimate of the same value: its spread gives the
    // standard error of the mean; 5 of them bound the mean's error.
    for (int c = 0; c < 3; ++c) {
        double sum = 0.0, sum2 = 0.0;
        const int n = int(image.texelCount());
        for (int t = 0; t < n; ++t) {
            sum += image.data[size_t(t) * 4 + c];
            sum2 += double(image.data[size_t(t) * 4 + c]) * image.data[size_t(t) * 4 + c];
        }
        const double mean = sum / n, var = std::max(sum2 / n - mean * mean, 0.0);
        EXPECT_NEAR(mean, expected[c], 5.0 * std::sqrt(var / n) + 1e-6) << "channel " << c;
        // MIS with the map's distribution keeps the noise low: 5% per pixel at 64 pairs
        EXPECT_LT(std::sqrt(var), 0.05 * expected[c]) << "channel " << c;
    }
    EXPECT_EQ(stats.shadow_rays, 0u);  // flat: nothing is in the way
}

// --- V-grooves under a uniform sky: the view factor of the sky ---------------------------
//
// Tiled grooves along v with 45 degree walls (2 N d = 1). A point of facet A (groove
// coordinate x in [0, w/2], normal (1, 0, 1)/sqrt 2) sees the sky between its own facet's
// upward tangent t = (-1, 0, 1)/sqrt 2 and the far ridge (x = w, height d); with ridge
// direction r, the view factor of that wedge of an infinitely long groove is
// F = (1 - r.t) / 2 (the differential strip's crossed-strings result), so with Lambert albedo
// rho and no interreflection L = rho L_sky F. Facet B mirrors A.
TEST(EnvTrace, VGrooveUnderUniformSkyMatchesViewFactor) {
    constexpr int kGrooves = 2, kPerGroove = 64, kResolution = 128;
    const float depth = 0.5f / kGrooves;
    Scene s = basicScene(test::vGrooves(kGrooves, kPerGroove, true), depth, true, kResolution, 1);
    s.environment = std::make_shared<Environment>(Environment::fromValue(glm::vec3(1.0f)));
    s.environment_samples = 32;
    const Image image = renderEnvironmentImage(s, dir(0, 0));
    const float w = 1.0f / kGrooves;
    const glm::vec2 t = glm::normalize(glm::vec2(-1.0f, 1.0f));
    int checked = 0;
    for (int px = 0; px < kResolution; ++px) {
        const float u = (float(px) + 0.5f) / kResolution;
        float x = u - std::floor(u / w) * w;
        if (x > 0.5f * w) x = w - x;  // facet B: the mirror image
        // cells touching a crease shade with blended normals: skip them
        const float cell = 1.0f / (kGrooves * kPerGroove);
        if (x < 1.5f * cell || x > 0.5f * w - 1.5f * cell) continue;
        const float h = depth * (1.0f - 2.0f * kGrooves * x);
        const glm::vec2 r = glm::normalize(glm::vec2(w - x, depth - h));
        const float expected = 0.5f * 0.5f * (1.0f - glm::dot(r, t));
        double sum = 0.0, sum2 = 0.0;
        for (int py = 0; py < kResolution; ++py) {
            const double value = image.at(px, py, 0);
            sum += value;
            sum2 += value * value;
        }
        const double mean = sum / kResolution;
        const double se = std::sqrt(std::max(sum2 / kResolution - mean * mean, 0.0) / kResolution);
        // 5 standard errors of the column's mean (its rows are independent estimates)
        EXPECT_NEAR(mean, expected, 5.0 * se + 1e-5) << "px " << px << " x " << x;
        ++checked;
    }
    EXPECT_GT(checked, kResolution / 2);
}

TEST(EnvTrace, EnvironmentSamplerMatchesItsPdf) {
    for (int width : {16, 64}) {
        const Environment e = testSky(width);
        const auto result = chi2Test(
            [&](Rng& rng, glm::vec3* w) {
                const glm::vec2 xi(rng.uniform(), rng.uniform());
                return e.sample(xi, w) > 0.0f;
            },
            [&](const glm::vec3& w) { return double(e.pdf(w)); }, 400000);
        // Sidak-corrected 1% over the two maps
        EXPECT_GT(result.p_value, test::sidakSignificance(0.01, 2)) << result.summary;
    }
}

TEST(EnvTrace, SampleDensityIsTheMapsMaximumChannel) {
    const Environment e = testSky(32);
    glm::vec3 w;
    Rng rng(3, 0, 0, 0, 0);
    for (int k = 0; k < 1000; ++k) {
        const float p = e.sample({rng.uniform(), rng.uniform()}, &w);
        ASSERT_GT(w.z, -1e-6f);
        const glm::vec3 l = e.radiance(w);
        // pdf = max channel / sum of max channel x solid angle: the ratio is one constant
        static const float ratio = p / std::max({l.x, l.y, l.z});
        EXPECT_NEAR(p / std::max({l.x, l.y, l.z}), ratio, 1e-4f * ratio);
    }
}

TEST(EnvTrace, DiscretizedImageFoldsTheDirections) {
    Scene s = basicScene(flatHeight(), 0.1f, true, 8, 1);
    s.environment = std::make_shared<Environment>(testSky());
    const Image image = renderDiscretizedEnvironmentImage(s, dir(30, 0));
    const DirectionIrradiance e = directionIrradiance(*s.environment);
    glm::vec3 expected(0.0f);
    for (int i = 0; i < kDirectionCount; ++i)
        expected += e[size_t(i)] * 0.5f / kPi * std::cos(direction(i).theta);
    for (int c = 0; c < 3; ++c)
        // 81 float sums of products: 1e-5 relative
        EXPECT_NEAR(image.at(3, 4, c), expected[c], 1e-5f * expected[c]);
    // the 81 directions' cosines differ from the hemisphere's: a few percent on a plane
    const glm::vec3 exact = 0.5f / kPi * s.environment->horizontalIrradiance();
    EXPECT_NEAR(expected.y, exact.y, 0.1f * exact.y);
}

TEST(EnvTrace, ImagesDoNotDependOnTheThreadCount) {
    Scene s = basicScene(test::randomHeights(16, 16, 5), 0.1f, false, 16, 4);
    s.environment = std::make_shared<Environment>(testSky(32));
    s.environment_samples = 4;
    const Image all = renderEnvironmentImage(s, dir(30, 60));
    Image one;
    {
        const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        one = renderEnvironmentImage(s, dir(30, 60));
    }
    EXPECT_EQ(all.data, one.data);  // bit for bit: every draw is keyed by its pixel
    s.btf.seed = 1;
    EXPECT_NE(renderEnvironmentImage(s, dir(30, 60)).data, all.data);  // the seed does matter
}

TEST(EnvTrace, Refusals) {
    Scene s = basicScene(flatHeight(), 0.1f, true, 8, 1);
    EXPECT_NE(
        test::errorOf([&] { renderEnvironmentImage(s, dir(0, 0)); }).find("light.environment"),
        std::string::npos);
    s.environment = std::make_shared<Environment>(Environment::fromValue(glm::vec3(1.0f)));
    s.bounces = 1;
    EXPECT_NE(test::errorOf([&] { renderEnvironmentImage(s, dir(0, 0)); }).find("bounces=0"),
              std::string::npos);
}

}  // namespace
}  // namespace btf
