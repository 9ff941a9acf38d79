// The BTF and mixed renderers (runtime/btf_renderer.h) on headless EGL (Mesa llvmpipe in CI)
// against the package's own CPU reconstruction (core/package.h reconstructImage) and a CPU
// transcription of thesis algorithm 4, on a small synthetic package (tests/gl/test_package.h).
#include "core/directions.h"
#include "core/math.h"
#include "core/package.h"
#include "core/projection.h"
#include "core/shared_glsl.h"
#include "core/ycbcr.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "test_package.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace btf {
namespace {

// One context and upload per package for the whole suite, released before the process ends
// (GL objects must go before the EGL display does).
class BtfRenderer : public testing::Test {
protected:
    static void SetUpTestSuite() {
        test::TestPackageOptions o;
        direct_package_ = std::make_unique<Package>(test::makeTestPackage(o));
        o.fit = true;
        fit_package_ = std::make_unique<Package>(test::makeTestPackage(o));
        direct_ = std::make_unique<HeadlessRenderer>(*direct_package_);
        fit_ = std::make_unique<HeadlessRenderer>(*fit_package_);
    }
    static void TearDownTestSuite() {
        fit_.reset();
        direct_.reset();
    }
    static HeadlessRenderer& renderer(bool fit = false) { return fit ? *fit_ : *direct_; }
    static const Package& package(bool fit = false) {
        return fit ? *fit_package_ : *direct_package_;
    }

    static inline std::unique_ptr<Package> direct_package_, fit_package_;
    static inline std::unique_ptr<HeadlessRenderer> direct_, fit_;
};

Image renderRectified(HeadlessRenderer& r, const Direction& view, const RenderSettings& s) {
    ViewSpec v;
    v.theta = view.theta;
    v.phi = view.phi;
    v.rectified = true;
    v.width = v.height = r.textures().info().resolution;
    return r.render(makeCamera(r.textures().info(), v), s);
}

RenderSettings btfSettings(Interpolation interpolation, float lod, const Direction& light) {
    RenderSettings s;
    s.mode = RenderMode::Btf;
    s.interpolation = interpolation;
    s.lod = lod;
    s.light = light.vector();
    return s;
}

// Largest |a - b| over RGB of all pixels; every pixel must be covered (a tiled surface).
float maxDifference(const Image& gl, const Image& reference) {
    float worst = 0.0f;
    for (int y = 0; y < gl.height; ++y)
        for (int x = 0; x < gl.width; ++x) {
            EXPECT_EQ(gl.at(x, y, 3), 1.0f) << "pixel " << x << "," << y << " not covered";
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(gl.at(x, y, c) - reference.at(x, y, c)));
        }
    return worst;
}

// Float sums of ~30 products of values below 1 in a different order: rounding is ~1e-6.
constexpr float kSumTolerance = 2e-5f;

TEST_F(BtfRenderer, NearestAtLod0ReproducesThePackagesReconstruction) {
    for (int view : {0, 3, 11, 25, 44, 70, 80})
        for (int light : {0, 9, 40, 77}) {
            const Image gl =
                renderRectified(renderer(), direction(view),
                                btfSettings(Interpolation::Nearest, 0.0f, direction(light)));
            const Image cpu = reconstructImage(package(), view, light, 0);
            EXPECT_LT(maxDifference(gl, cpu), kSumTolerance)
                << "view " << view << " light " << light;
        }
}

TEST_F(BtfRenderer, LevelOfDetailDropsAndFadesTheFinestLevels) {
    const int view = 20, light = 33;
    const Direction v = direction(view), l = direction(light);
    const int levels = package().info.levels();
    std::vector<Image> by_level;
    for (int k = 0; k <= levels; ++k)
        by_level.push_back(reconstructImage(package(), view, light, k));
    // Integer lod k: levels k..L-1 (lod = L: the mean alone).
    for (int k = 0; k <= levels; ++k) {
        const Image gl =
            renderRectified(renderer(), v, btfSettings(Interpolation::Nearest, float(k), l));
        EXPECT_LT(maxDifference(gl, by_level[size_t(k)]), kSumTolerance) << "lod " << k;
    }
    // lod 1.25: level 1 weighted 0.75, i.e. 0.75 rec(1) + 0.25 rec(2) (YCbCr -> RGB is linear).
    Image blend = by_level[1];
    for (size_t i = 0; i < blend.data.size(); ++i)
        blend.data[i] = 0.75f * by_level[1].data[i] + 0.25f * by_level[2].data[i];
    const Image gl = renderRectified(renderer(), v, btfSettings(Interpolation::Nearest, 1.25f, l));
    EXPECT_LT(maxDifference(gl, blend), kSumTolerance);
}

TEST_F(BtfRenderer, ComponentPresetSumsOnlyTheFirstComponents) {
    // Preset 3/1/0 of the 5/2/1 package = the package with every later eigen-ABRDF zeroed.
    const std::array<int, 3> preset{3, 1, 0};
    Package cut = package();
    const PackageLayout layout = packageLayout(cut.info.level_sizes, cut.info.components);
    for (int k = 0; k < cut.info.levels(); ++k)
        for (int c = 0; c < 3; ++c)
            for (int j = preset[size_t(c)]; j < cut.info.components[size_t(c)]; ++j)
                for (int view = 0; view < kDirectionCount; ++view)
                    for (int light = 0; light < kDirectionCount; ++light) {
                        const glm::ivec2 t = layout.eigenTexel(k, layout.group(c, j), view, light);
                        cut.eigen.at(t.x, t.y, j % kComponentsPerTexel) = 0.0f;
                    }
    RenderSettings s = btfSettings(Interpolation::Nearest, 0.0f, direction(12));
    s.components = preset;
    const Image gl = renderRectified(renderer(), direction(30), s);
    EXPECT_LT(maxDifference(gl, reconstructImage(cut, 30, 12, 0)), kSumTolerance);
    // and the preset does change the image
    EXPECT_GT(maxDifference(gl, reconstructImage(package(), 30, 12, 0)), 1e-3f);
}

// CPU transcription of thesis algorithm 4 for the rectified image of a (not necessarily set)
// view on the tiled test package: every pixel's ray enters the volume's top at h = depth.
Image algorithm4(const Package& p, const Direction& view, const Direction& light,
                 Interpolation interpolation) {
    const int r = p.info.resolution;
    const PackageLayout layout = packageLayout(p.info.level_sizes, p.info.components);
    const RectifyingProjection camera =
        viewProjection(view.theta, view.phi, p.info.depth, p.info.tiled);
    const glm::vec3 v = glm::normalize(glm::vec3(camera.tx, camera.ty, 1.0f));
    const glm::vec3 l = light.vector();
    auto triple = [&](const glm::vec3& w, std::array<int, 3>& index, std::array<float, 3>& weight) {
        float theta, phi;
        sphericalAngles(w, theta, phi);
        const int x = std::min(int(phi / (2.0f * kPi) * kIndexMapWidth), kIndexMapWidth - 1);
        const int y =
            std::clamp(int(theta / (0.5f * kPi) * kIndexMapHeight), 0, kIndexMapHeight - 1);
        for (int c = 0; c < 3; ++c) {
            index[size_t(c)] = int(std::lround(p.index.at(x, y, c)));
            weight[size_t(c)] = p.index_weight.at(x, y, c);
        }
    };
    std::array<int, 3> views, lights;
    std::array<float, 3> view_weights, light_weights;
    triple(v, views, view_weights);
    triple(l, lights, light_weights);
    const int nearest_view = nearestDirection(v), nearest_light = nearestDirection(l);
    auto levelSum = [&](int vi, int li, const glm::vec3& point) {
        const RectifyingProjection q = RectifyingProjection::fromParameters(
            {p.projection.at(0, vi, 0), p.projection.at(0, vi, 1), p.projection.at(0, vi, 2),
             p.projection.at(1, vi, 0), p.projection.at(1, vi, 1), p.projection.at(1, vi, 2)});
        // the tiled BTF's lattice reduction, the one btf_common.glsl imagePoint applies
        const glm::vec2 xy = glsl::periodImagePoint(q.apply(point), {q.sx, q.sy});
        const int px = std::clamp(int(std::floor(xy.x * float(r))), 0, r - 1);
        const int py = std::clamp(int(std::floor((1.0f - xy.y) * float(r))), 0, r - 1);
        glm::vec3 ycc(0.0f);
        for (int k = 0; k < p.info.levels(); ++k)
            for (int c = 0; c < 3; ++c)
                for (int j = 0; j < p.info.components[c]; ++j)
                    ycc[c] += weightValue(p, layout, k, c, j, px >> k, py >> k) *
                              eigenValue(p, layout, k, c, j, vi, li);
        return ycc;
    };
    Image out(r, r, 3);
    for (int y = 0; y < r; ++y)
        for (int x = 0; x < r; ++x) {
            const glm::vec3 point = camera.unproject(
                {(float(x) + 0.5f) / float(r), 1.0f - (float(y) + 0.5f) / float(r)}, p.info.depth);
            glm::vec3 ycc(0.0f);
            if (interpolation == Interpolation::Full) {
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j)
                        ycc += view_weights[size_t(i)] * light_weights[size_t(j)] *
                               (meanValue(p, views[size_t(i)], lights[size_t(j)]) +
                                levelSum(views[size_t(i)], lights[size_t(j)], point));
            } else {
                if (interpolation == Interpolation::Mean) {
                    for (int i = 0; i < 3; ++i)
                        for (int j = 0; j < 3; ++j)
                            ycc += view_weights[size_t(i)] * light_weights[size_t(j)] *
                                   meanValue(p, views[size_t(i)], lights[size_t(j)]);
                } else if (interpolation == Interpolation::Fit) {
                    ycc = evalMeanFit(*p.mean_fit, l, v);
                } else {
                    ycc = meanValue(p, nearest_view, nearest_light);
                }
                ycc += levelSum(nearest_view, nearest_light, point);
            }
            const glm::vec3 rgb = ycbcrToRgb(ycc);
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = rgb[c];
        }
    return out;
}

TEST_F(BtfRenderer, InterpolationsFollowAlgorithm4) {
    // Directions between the set's: every interpolation weight is in play.
    const Direction view{radians(40.0f), radians(100.0f)}, light{radians(25.0f), radians(250.0f)};
    for (const auto interpolation :
         {Interpolation::Nearest, Interpolation::Mean, Interpolation::Full, Interpolation::Fit}) {
        const bool fit = interpolation == Interpolation::Fit;
        const Image gl =
            renderRectified(renderer(fit), view, btfSettings(interpolation, 0.0f, light));
        const Image cpu = algorithm4(package(fit), view, light, interpolation);
        // The GL view direction comes from unprojecting the camera (float matrices), the CPU
        // one from the projection: a ~1e-7 difference, which moves no index-map texel here.
        EXPECT_LT(maxDifference(gl, cpu), kSumTolerance) << toString(interpolation);
    }
}

TEST_F(BtfRenderer, MixedModeBlendsReliefAndBtfByLod) {
    const Direction view{radians(30.0f), radians(45.0f)}, light{radians(35.0f), radians(200.0f)};
    RenderSettings s = btfSettings(Interpolation::Full, 0.0f, light);
    s.mode = RenderMode::Relief;
    const Image relief = renderRectified(renderer(), view, s);
    s.mode = RenderMode::Btf;
    const Image btf = renderRectified(renderer(), view, s);
    s.mode = RenderMode::Mixed;
    s.lod = -1.0f;
    EXPECT_LT(maxDifference(renderRectified(renderer(), view, s), relief), 1e-6f);
    s.lod = 0.0f;
    EXPECT_LT(maxDifference(renderRectified(renderer(), view, s), btf), 1e-6f);
    s.lod = -0.25f;  // weights 0.25 relief, 0.75 BTF
    Image blend = btf;
    for (size_t i = 0; i < blend.data.size(); ++i)
        blend.data[i] = 0.25f * relief.data[i] + 0.75f * btf.data[i];
    EXPECT_LT(maxDifference(renderRectified(renderer(), view, s), blend), 1e-5f);
}

// Every mode and interpolation, orbit camera, distance-based lod: finite, non-empty images.
TEST_F(BtfRenderer, EveryModeAndInterpolationRendersFiniteNonEmptyImages) {
    for (bool tiled : {true, false}) {
        test::TestPackageOptions o;
        o.tiled = tiled;
        o.fit = true;
        HeadlessRenderer r(test::makeTestPackage(o));
        for (float distance : {0.3f, 12.0f}) {
            ViewSpec v;
            v.theta = radians(50.0f);
            v.phi = radians(30.0f);
            v.distance = distance;
            v.width = 96;
            v.height = 64;
            const Camera camera = makeCamera(r.textures().info(), v);
            for (const auto mode : {RenderMode::Relief, RenderMode::Btf, RenderMode::Mixed})
                for (const auto interpolation : {Interpolation::Nearest, Interpolation::Mean,
                                                 Interpolation::Full, Interpolation::Fit})
                    for (const auto filter : {WeightFilter::Nearest, WeightFilter::Linear}) {
                        RenderSettings s;
                        s.mode = mode;
                        s.interpolation = interpolation;
                        s.weight_filter = filter;
                        s.light = sphericalDirection(radians(40.0f), radians(160.0f));
                        const Image image = r.render(camera, s);
                        int covered = 0;
                        bool finite = true;
                        double sum = 0;
                        for (size_t t = 0; t < image.texelCount(); ++t) {
                            covered += image.data[t * 4 + 3] > 0.0f;
                            for (int c = 0; c < 4; ++c)
                                finite &= std::isfinite(image.data[t * 4 + c]);
                            sum += image.data[t * 4 + 1];
                        }
                        SCOPED_TRACE(testing::Message()
                                     << (tiled ? "tiled" : "block") << " distance " << distance
                                     << " " << toString(mode) << " " << toString(interpolation));
                        EXPECT_TRUE(finite);
                        EXPECT_GT(covered, 0);
                        EXPECT_NE(sum, 0.0);
                    }
        }
    }
}

TEST_F(BtfRenderer, FitNeedsAFittedMeanAndBtfModesNeedBtfParts) {
    RenderSettings s;
    s.mode = RenderMode::Btf;
    s.interpolation = Interpolation::Fit;
    ViewSpec v;
    v.width = v.height = 8;
    const Camera camera = makeCamera(renderer().textures().info(), v);
    EXPECT_THROW(renderer(false).render(camera, s), Error);
    Package relief_only = test::makeTestPackage();
    relief_only.eigen = relief_only.weight = relief_only.mean = Image();
    HeadlessRenderer r(relief_only);
    s.interpolation = Interpolation::Full;
    EXPECT_THROW(r.render(camera, s), Error);
    s.mode = RenderMode::Relief;
    EXPECT_NO_THROW(r.render(camera, s));
}

TEST_F(BtfRenderer, TextureTableListsEveryPartWithItsBytes) {
    const auto& textures = renderer().textures().textures();
    size_t total = 0;
    for (const auto& [name, bytes] : packagePartBytes(package())) {
        const auto it = std::find_if(textures.begin(), textures.end(),
                                     [&](const TextureInfo& t) { return t.name == name; });
        ASSERT_NE(it, textures.end()) << name;
        EXPECT_EQ(it->bytes, bytes) << name;
        total += bytes;
    }
    EXPECT_EQ(renderer().textures().totalBytes(), total);
    EXPECT_NE(textureTable(textures).find("total"), std::string::npos);
}

}  // namespace
}  // namespace btf
