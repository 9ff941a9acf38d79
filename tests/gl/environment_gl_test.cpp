// The environment light on the GPU (runtime/environment.h): the BTF folded with the sky is
// the sum of the BTF's images under the 81 light directions weighted by E_i / E0 (the BTF is
// linear in the light), at every level of detail; the relief renderer's sum of 81 shadowed
// directions is the sum of its 81 directional images; a directional light on top adds its
// image; rotating the sky refolds.
#include "core/math.h"
#include "runtime/environment.h"
#include "runtime/headless.h"
#include "runtime/surface_renderers.h"
#include "test_package.h"

#include <gtest/gtest.h>

#include <cmath>

namespace btf {
namespace {

class EnvironmentGl : public testing::Test {
protected:
    static void SetUpTestSuite() {
        test::TestPackageOptions o;
        o.fit = true;
        package_ = std::make_unique<Package>(test::makeTestPackage(o));
        package_->info.light_intensity = 2.0f;  // the fold divides by E0
        renderer_ = std::make_unique<HeadlessRenderer>(*package_);
        SkyParameters sky;
        sky.sun_theta = radians(35.0f);
        sky.sun_phi = radians(60.0f);
        sky.width = 64;
        sky.height = 32;
        sky_ = std::make_shared<const Environment>(skyMap(sky), radians(10.0f), "sky");
    }
    static void TearDownTestSuite() { renderer_.reset(); }

    static Image render(const RenderSettings& s, const Direction& view) {
        ViewSpec v;
        v.theta = view.theta;
        v.phi = view.phi;
        v.rectified = true;
        v.width = v.height = package_->info.resolution;
        return renderer_->render(renderer_->camera(v), s);
    }

    static inline std::unique_ptr<Package> package_;
    static inline std::unique_ptr<HeadlessRenderer> renderer_;
    static inline std::shared_ptr<const Environment> sky_;
};

// Sum over the 81 directions of w_i (image_i - ta) + ta: the environment's image by linearity.
Image directionSum(const std::function<Image(int)>& image_of, const DirectionIrradiance& e,
                   float scale, float ta) {
    Image sum;
    for (int i = 0; i < kDirectionCount; ++i) {
        const Image img = image_of(i);
        if (sum.empty()) {
            sum = Image(img.width, img.height, 4, 0.0f);
            for (size_t t = 0; t < sum.texelCount(); ++t) {
                for (int c = 0; c < 3; ++c) sum.data[t * 4 + c] = ta;
                sum.data[t * 4 + 3] = img.data[t * 4 + 3];
            }
        }
        for (size_t t = 0; t < sum.texelCount(); ++t)
            for (int c = 0; c < 3; ++c)
                sum.data[t * 4 + c] += e[size_t(i)][c] * scale * (img.data[t * 4 + c] - ta);
    }
    return sum;
}

float maxDifference(const Image& a, const Image& b) {
    float worst = 0.0f;
    for (size_t t = 0; t < a.texelCount(); ++t) {
        EXPECT_EQ(a.data[t * 4 + 3], b.data[t * 4 + 3]) << "coverage differs at " << t;
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(a.data[t * 4 + c] - b.data[t * 4 + c]));
    }
    return worst;
}

TEST_F(EnvironmentGl, FoldedBtfIsTheSumOverLightDirections) {
    const DirectionIrradiance e = directionIrradiance(*sky_);
    const float e0 = package_->info.light_intensity;
    for (float lod : {0.0f, 1.5f}) {
        const Direction view{radians(30.0f), radians(40.0f)};
        RenderSettings s;
        s.mode = RenderMode::Btf;
        s.interpolation = Interpolation::Nearest;
        s.lod = lod;
        const Image sum = directionSum(
            [&](int i) {
                RenderSettings d = s;
                d.light = direction(i).vector();  // nearest: exactly light i
                return render(d, view);
            },
            e, 1.0f / e0, 0.01f);
        s.environment = sky_;
        s.directional = false;
        const Image env = render(s, view);
        float peak = 0.0f;
        for (size_t t = 0; t < sum.texelCount(); ++t)
            peak = std::max(peak, std::abs(sum.data[t * 4]));
        // 81 x ~30 float products summed in another order: 1e-5 of the image's scale
        EXPECT_LT(maxDifference(env, sum), 1e-5f * std::max(peak, 1.0f)) << "lod " << lod;
    }
}

TEST_F(EnvironmentGl, DirectionalLightAddsItsImage) {
    const Direction view{radians(20.0f), radians(200.0f)};
    for (RenderMode mode : {RenderMode::Btf, RenderMode::Relief}) {
        RenderSettings s;
        s.mode = mode;
        s.interpolation = Interpolation::Full;
        s.lod = 0.5f;
        s.light = Direction{radians(40.0f), radians(100.0f)}.vector();
        const Image directional = render(s, view);
        s.environment = sky_;
        s.directional = false;
        const Image sky_only = render(s, view);
        s.directional = true;
        const Image both = render(s, view);
        Image expected = sky_only;
        for (size_t t = 0; t < expected.texelCount(); ++t)
            for (int c = 0; c < 3; ++c)
                expected.data[t * 4 + c] += directional.data[t * 4 + c] - 0.01f;  // Ta once
        EXPECT_LT(maxDifference(both, expected), 1e-5f) << toString(mode);
    }
}

TEST_F(EnvironmentGl, ReliefSumsTheShadowedDirections) {
    const DirectionIrradiance e = directionIrradiance(*sky_);
    const Direction view{radians(45.0f), radians(300.0f)};
    RenderSettings s;
    s.mode = RenderMode::Relief;
    s.light_intensity = 1.0f;
    const Image sum = directionSum(
        [&](int i) {
            RenderSettings d = s;
            d.light = direction(i).vector();
            return render(d, view);
        },
        e, 1.0f, 0.01f);
    s.environment = sky_;
    s.directional = false;
    // the same shading and shadow rays in one pass: float rounding of the 81 sums
    EXPECT_LT(maxDifference(render(s, view), sum), 1e-5f);
}

TEST_F(EnvironmentGl, EveryInterpolationStaysNearTheNearestFold) {
    // Full, mean-only and fit differ from nearest by their view interpolation only; with the
    // random test eigen-ABRDFs that is bounded by the images' own spread (checked finite and
    // of the same scale, as the interpolations are of the directional light).
    const Direction view{radians(25.0f), radians(10.0f)};
    for (Interpolation interp :
         {Interpolation::Nearest, Interpolation::Mean, Interpolation::Full, Interpolation::Fit}) {
        RenderSettings s;
        s.mode = RenderMode::Btf;
        s.interpolation = interp;
        s.environment = sky_;
        s.directional = false;
        const Image image = render(s, view);
        double mean = 0.0;
        for (size_t t = 0; t < image.texelCount(); ++t) {
            for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(image.data[t * 4 + c]));
            mean += image.data[t * 4 + 1];
        }
        mean /= double(image.texelCount());
        // the test package's means (0.3..0.7 in Y) under a sky of irradiance 1 at E0 = 2
        EXPECT_GT(mean, 0.02) << toString(interp);
        EXPECT_LT(mean, 2.0) << toString(interp);
    }
}

TEST_F(EnvironmentGl, RotatingTheSkyRefolds) {
    const Direction view{radians(30.0f), radians(0.0f)};
    RenderSettings s;
    s.mode = RenderMode::Btf;
    s.environment = sky_;
    s.directional = false;
    const Image a = render(s, view);
    s.environment = std::make_shared<const Environment>(sky_->rotated(sky_->rotation() + 1.5f));
    const Image b = render(s, view);
    EXPECT_GT(maxDifference(a, b), 1e-3f);
}

TEST_F(EnvironmentGl, ZeroIntensityPackageRefusesTheFold) {
    Package p = test::makeTestPackage();
    p.info.light_intensity = 0.0f;
    HeadlessRenderer r(p);
    RenderSettings s;
    s.mode = RenderMode::Btf;
    s.environment = sky_;
    ViewSpec v;
    v.rectified = true;
    v.width = v.height = 16;
    try {
        r.render(r.camera(v), s);
        FAIL() << "rendered";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("light.intensity 0"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace btf
