// The curved renderer (runtime/curved_renderer.h, thesis 4.3) on headless EGL: the base maps
// against BaseSurface::frame, the silhouette of a sphere with a constant height field against
// the analytic projection of the larger sphere, and finite images of the torus in every mode,
// on small in-process packages (tests/gl/test_package.h).
#include "core/base_surface.h"
#include "core/math.h"
#include "core/relief_map.h"
#include "runtime/base_maps.h"
#include "runtime/curved_renderer.h"
#include "runtime/gl_context.h"
#include "runtime/headless.h"
#include "test_package.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace btf {
namespace {

// A test package (random BTF, smooth tiled height field) laid on `base`.
Package curvedPackage(const std::string& base, float depth, const Image* height = nullptr) {
    test::TestPackageOptions o;
    o.depth = depth;
    Package p = test::makeTestPackage(o);
    p.info.scene_json = R"({"tiled": true, "base": )" + base + "}";
    const nlohmann::json b = nlohmann::json::parse(base);
    p.info.base_shape = parseName<BaseShape>(b.at("shape").get<std::string>()).value();
    p.info.base_params = b.at("params").dump();
    if (height) p.relief = buildReliefMap(*height, depth, true).texels;
    return p;
}

const char* const kTorus = R"({"shape": "torus", "params": {"repeat": [4, 2]}})";
const char* const kSphere = R"({"shape": "sphere", "params": {"repeat": [4, 2]}})";

TEST(CurvedMaps, FramesAreOrthonormalAndMatchTheBase) {
    GlContext context;
    const BaseSurface base =
        BaseSurface::make(BaseShape::Torus, nlohmann::json::parse(R"({"repeat": [4, 2]})"), true);
    const BaseMaps maps(base, 16);
    ASSERT_EQ(maps.width(), 64);
    ASSERT_EQ(maps.height(), 32);
    const std::vector<float> normal = maps.read(0), tangent = maps.read(1),
                             curvature = maps.read(2);
    float worst_angle = 0.0f, worst_scale = 0.0f, worst_dot = 0.0f, worst_curvature = 0.0f;
    for (int j = 0; j < maps.height(); ++j)
        for (int i = 0; i < maps.width(); ++i) {
            const size_t t = (size_t(j) * size_t(maps.width()) + size_t(i)) * 4;
            const glm::vec3 n(normal[t], normal[t + 1], normal[t + 2]);
            const glm::vec3 tg(tangent[t], tangent[t + 1], tangent[t + 2]);
            const glm::vec2 uv((float(i) + 0.5f) / float(maps.width()) * base.repeat().x,
                               (float(j) + 0.5f) / float(maps.height()) * base.repeat().y);
            const BaseFrame f = base.frame(uv);
            EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);  // renormalized by the shader
            EXPECT_NEAR(glm::length(tg), 1.0f, 1e-5f);
            worst_dot = std::max(worst_dot, std::abs(glm::dot(n, tg)));
            worst_angle = std::max({worst_angle, std::acos(std::min(glm::dot(n, f.normal), 1.0f)),
                                    std::acos(std::min(glm::dot(tg, f.tangent), 1.0f))});
            worst_scale = std::max({worst_scale, std::abs(normal[t + 3] / f.scale.x - 1.0f),
                                    std::abs(tangent[t + 3] / f.scale.y - 1.0f)});
            // torus normal curvatures: cos b / (R + r cos b) around the axis, 1 / r round
            // the tube (R = 1, r = 0.4, b the tube angle)
            const float b = 2.0f * kPi * uv.y / base.repeat().y;
            const float k_u = std::cos(b) / (1.0f + 0.4f * std::cos(b)), k_v = 1.0f / 0.4f;
            worst_curvature = std::max({worst_curvature, std::abs(curvature[t] - k_u),
                                        std::abs(curvature[t + 1] - k_v) / k_v});
        }
    // The maps interpolate vertex frames linearly over triangles two texels wide: 16 around
    // the tube, a = 2 pi / 16 = 0.39 rad apart, where a blend of unit vectors is off by up to
    // a^2 / 8 = 0.019 in angle, N.T and relative scale.
    EXPECT_LT(worst_dot, 0.02f);
    EXPECT_LT(worst_angle, 0.02f);
    EXPECT_LT(worst_scale, 0.02f);
    // Curvatures: linear interpolation of k_u(b) = cos b / (R + r cos b), |k_u''| <= 2.78, is
    // off by up to a^2 / 8 x 2.78 = 0.054 (k_v is constant).
    EXPECT_LT(worst_curvature, 0.06f);
}

// A sphere of radius 1 under a constant height c renders the sphere of radius 1 + k depth c:
// its silhouette must be the analytic disc of that sphere's perspective projection, not the
// base sphere's (several pixels smaller here).
TEST(CurvedRenderer, ConstantHeightSphereHasTheLargerSphereSilhouette) {
    const float depth = 0.3f, c = 0.6f;
    const Image height(16, 16, 1, c);
    const Package package = curvedPackage(kSphere, depth, &height);
    HeadlessRenderer renderer(package);
    const BaseSurface base = *packageBase(package.info);
    const float rho = 1.0f + base.heightScale() * depth * c;
    const float base_radius = 1.0f;

    ViewSpec view;
    view.theta = radians(60.0f);
    view.phi = radians(30.0f);
    view.width = view.height = 96;
    const Camera camera = makeCamera(package.info, view);
    const OrbitView orbit = defaultOrbit(package.info, view);
    RenderSettings s;
    s.mode = RenderMode::Relief;
    s.light = sphericalDirection(radians(30.0f), radians(200.0f));
    const Image image = renderer.render(camera, s);

    // Pixel centre (col, row) sees the centre at angle atan(|ndc| tan(fovy / 2)) off the
    // axis (square image), so it is inside the disc when |ndc| < tan(asin(rho / D)) /
    // tan(fovy / 2). Its distance to the silhouette circle in pixels decides what must match.
    const float half_tan = std::tan(0.5f * orbit.fovy);
    auto discRadius = [&](float r) {  // in pixels
        return std::tan(std::asin(r / orbit.distance)) / half_tan * 0.5f * float(view.height);
    };
    const float radius = discRadius(rho);
    ASSERT_GT(radius - discRadius(base_radius), 4.0f);  // the test can tell the two apart
    int mismatched = 0, covered = 0;
    for (int row = 0; row < view.height; ++row)
        for (int col = 0; col < view.width; ++col) {
            const float x = float(col) + 0.5f - 0.5f * float(view.width);
            const float y = float(row) + 0.5f - 0.5f * float(view.height);
            const float r = std::sqrt(x * x + y * y);
            const float alpha = image.at(col, row, 3);
            covered += alpha > 0.5f;
            for (int ch = 0; ch < 3; ++ch) ASSERT_TRUE(std::isfinite(image.at(col, row, ch)));
            // Within a pixel of the circle either answer is right: the pixel-centre sample
            // sits on the edge there, and the marching's constant steps may skip a grazing
            // chord shorter than a step (ds^2 / 8 rho ~ 1e-4 of the radius deep).
            if (std::abs(r - radius) < 1.0f) continue;
            if ((alpha > 0.5f) != (r < radius)) ++mismatched;
        }
    EXPECT_EQ(mismatched, 0) << "covered " << covered << " pixels, disc radius " << radius;
}

class CurvedTorus : public testing::Test {
protected:
    static void SetUpTestSuite() {
        package_ = std::make_unique<Package>(curvedPackage(kTorus, 0.08f));
        renderer_ = std::make_unique<HeadlessRenderer>(*package_);
    }
    static void TearDownTestSuite() {
        renderer_.reset();
        package_.reset();
    }
    static Image render(RenderMode mode, float theta_deg, Interpolation interp,
                        std::optional<float> lod, int size = 48) {
        ViewSpec view;
        view.theta = radians(theta_deg);
        view.phi = radians(20.0f);
        view.width = view.height = size;
        RenderSettings s;
        s.mode = mode;
        s.interpolation = interp;
        s.lod = lod;
        s.light = sphericalDirection(radians(50.0f), radians(120.0f));
        return renderer_->render(makeCamera(package_->info, view), s);
    }
    static inline std::unique_ptr<Package> package_;
    static inline std::unique_ptr<HeadlessRenderer> renderer_;
};

int coverage(const Image& image) {
    int n = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) n += image.at(x, y, 3) > 0.5f;
    return n;
}

void expectFinite(const Image& image, const std::string& what) {
    for (float v : image.data) ASSERT_TRUE(std::isfinite(v)) << what;
}

TEST_F(CurvedTorus, RendersFiniteImagesInEveryMode) {
    ASSERT_NE(renderer_->curved(), nullptr);
    // Top view, an oblique one and a grazing one (the torus seen almost edge-on).
    for (float theta : {0.0f, 55.0f, 88.0f}) {
        const std::string at = " at theta " + std::to_string(theta);
        const Image relief = render(RenderMode::Relief, theta, Interpolation::Full, std::nullopt);
        expectFinite(relief, "relief" + at);
        // The torus (outer radius 1.4 + the volume) fills 80% of the image height's half
        // around its centre from above and a thinner band edge-on: at least 5% covered.
        EXPECT_GT(coverage(relief), relief.width * relief.height / 20) << at;
        for (Interpolation interp :
             {Interpolation::Nearest, Interpolation::Mean, Interpolation::Full}) {
            const Image btf = render(RenderMode::Btf, theta, interp, 0.5f);
            expectFinite(btf, std::string("btf ") + toString(interp) + at);
            // the marching decides the silhouette in both modes
            EXPECT_EQ(coverage(btf), coverage(relief)) << toString(interp) << at;
        }
        for (std::optional<float> lod :
             {std::optional<float>(-0.5f), std::optional<float>(), std::optional<float>(2.0f)}) {
            const Image mixed = render(RenderMode::Mixed, theta, Interpolation::Full, lod);
            expectFinite(mixed, "mixed" + at);
            EXPECT_EQ(coverage(mixed), coverage(relief)) << at;
        }
    }
}

TEST_F(CurvedTorus, ThesisLookupAndAlgorithmFiveScalingRenderFinite) {
    CurvedRenderer& curved = *renderer_->curved();
    const CurvedOptions saved = curved.options();
    // the thesis's lookup at the entry and algorithm 5's scaling factors (the defaults are the
    // hit lookup and the scaling factors at height)
    curved.options().btf_frame = BtfFrame::Entry;
    curved.options().btf_point = BtfPoint::Entry;
    curved.options().scale_at_height = false;
    const Image btf = render(RenderMode::Btf, 70.0f, Interpolation::Full, 0.0f);
    const Image relief = render(RenderMode::Relief, 70.0f, Interpolation::Full, std::nullopt);
    curved.options().flat_reference = true;
    const Image reference = render(RenderMode::Btf, 70.0f, Interpolation::Full, 0.0f);
    curved.options() = saved;
    expectFinite(reference, "flat reference");
    EXPECT_EQ(coverage(reference), coverage(relief));
    expectFinite(btf, "btf, entry lookup");
    expectFinite(relief, "relief, base scaling factors");
    EXPECT_GT(coverage(relief), 0);
}

// The sphere's poles: s_u vanishes there and rays cross from one meridian to the opposite one
// (curved_common.glsl wrapPoles). Seen from above (the north pole in the middle) and from the
// side, in every mode.
TEST(CurvedSphere, RendersFiniteImagesAcrossThePoles) {
    const Package package = curvedPackage(kSphere, 0.1f);
    HeadlessRenderer renderer(package);
    for (float theta : {0.0f, 60.0f}) {
        ViewSpec view;
        view.theta = radians(theta);
        view.width = view.height = 48;
        const Camera camera = makeCamera(package.info, view);
        RenderSettings s;
        s.light = sphericalDirection(radians(20.0f), radians(45.0f));
        s.mode = RenderMode::Relief;
        const Image relief = renderer.render(camera, s);
        expectFinite(relief, "sphere relief");
        // the sphere's disc spans 80% of the image height: well over a third of the pixels
        EXPECT_GT(coverage(relief), relief.width * relief.height / 3);
        for (RenderMode mode : {RenderMode::Btf, RenderMode::Mixed}) {
            s.mode = mode;
            s.lod = -0.5f;
            const Image image = renderer.render(camera, s);
            expectFinite(image, std::string("sphere ") + toString(mode));
            EXPECT_EQ(coverage(image), coverage(relief)) << toString(mode);
        }
    }
}

// The curved path refuses --interp fit for a package with btf:mean = direct (the torus's),
// with the flat renderer's message.
TEST_F(CurvedTorus, FitNeedsAFittedMean) {
    ASSERT_FALSE(renderer_->textures().hasMeanFit());
    try {
        render(RenderMode::Btf, 0.0f, Interpolation::Fit, 0.5f);
        ADD_FAILURE() << "--interp fit rendered a package without a fitted mean";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--interp fit needs a package with a fitted mean"),
                  std::string::npos)
            << e.what();
    }
}

TEST_F(CurvedTorus, HasNoRectifiedFraming) {
    ViewSpec view;
    view.rectified = true;
    EXPECT_THROW(makeCamera(package_->info, view), Error);
}

}  // namespace
}  // namespace btf
