// Tiled BTFs (thesis 4.3.1): a tiled surface's images are one period of it seen through the
// top of the volume (core/projection.h tiledProjection), so
//   - the traced images are exactly periodic: moving the surface by half a period moves
//     every image by half its side, a whole number of pixels;
//   - the GL lookup depends on a point modulo one tile only: a render moved by one tile is
//     the same image (no seam can hide at tile borders), and the weight map's bilinear
//     filter runs across the image border as across any texel border.
// The projected-box framing used before held 1 + tan(theta) depth periods per image, a
// non-integer number of pixels each: the projection, trace and tile-shift tests fail with
// it (the shift by up to 0.9 in radiance); the border test fails with the weight filter
// clamped at the tile's edge texels (border step 8 times the largest interior step).
#include "core/directions.h"
#include "core/package.h"
#include "core/projection.h"
#include "core/scene.h"
#include "gl/test_package.h"
#include "runtime/camera.h"
#include "runtime/headless.h"
#include "synth/trace.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

namespace btf {
namespace {

// Image moved by (dx, dy) texels, wrapping around: out(x, y) = in(x + dx, y + dy).
Image circularShift(const Image& in, int dx, int dy) {
    Image out(in.width, in.height, in.channels);
    for (int y = 0; y < in.height; ++y)
        for (int x = 0; x < in.width; ++x)
            for (int c = 0; c < in.channels; ++c)
                out.at(x, y, c) = in.at((x + dx) % in.width, (y + dy) % in.height, c);
    return out;
}

TEST(TiledBtf, ProjectionMapsTheTopOfEveryViewToItsTextureCoordinates) {
    for (bool tiled : {true, false}) {
        test::TestPackageOptions o;
        o.tiled = tiled;
        const Package p = test::makeTestPackage(o);
        for (int view = 0; view < kDirectionCount; ++view) {
            const RectifyingProjection q = RectifyingProjection::fromParameters(
                {p.projection.at(0, view, 0), p.projection.at(0, view, 1),
                 p.projection.at(0, view, 2), p.projection.at(1, view, 0),
                 p.projection.at(1, view, 1), p.projection.at(1, view, 2)});
            const Direction d = direction(view);
            if (!tiled) {
                // non-tiled keeps the projected volume's box (README, "Rectified images")
                EXPECT_EQ(q.sx, rectifyingProjection(d.theta, d.phi, o.depth).sx);
                continue;
            }
            EXPECT_EQ(q.sx, 1.0f) << "view " << view;
            EXPECT_EQ(q.sy, 1.0f) << "view " << view;
            for (const glm::vec2 uv : {glm::vec2(0.0f), glm::vec2(0.3f, 0.8f), glm::vec2(1.0f)}) {
                const glm::vec2 xy = q.apply({uv.x, uv.y, o.depth});
                // x = u exactly but for the float rounding of tx depth (<= 11.4 x 0.08)
                EXPECT_NEAR(xy.x, uv.x, 1e-6f) << "view " << view;
                EXPECT_NEAR(xy.y, uv.y, 1e-6f) << "view " << view;
            }
        }
    }
}

// The scene with its height and textures moved by half a period in u and v.
Scene halfPeriodShifted(Scene scene) {
    const int w = scene.height.width, h = scene.height.height;
    auto shift = [&](Image& image) {
        if (image.width == w && image.height == h) image = circularShift(image, w / 2, h / 2);
    };
    shift(scene.height);
    shift(scene.ambient.image);
    shift(scene.diffuse.image);
    shift(scene.specular.image);
    return scene;
}

TEST(TiledBtf, TracedImagesAreOnePeriod) {
    // Stones, 32^2 heights, 16^2 images, one sample per pixel at its centre: a few ms each.
    const Scene scene = loadScene(
        test::sourcePath("scenes/stones.json"),
        {"btf.spp=1", "height.size=32", "btf.resolution=16", "tiled=true", "height.stones=4"});
    const Scene shifted = halfPeriodShifted(scene);
    const int r = scene.btf.resolution;
    // Oblique views in both axes (theta 51 and 68 degrees), a light of the set.
    for (int view : {25, 43}) {
        const Image a = renderImage(scene, direction(view), direction(40));
        const Image b = renderImage(shifted, direction(view), direction(40));
        // h'(u, v) = h(u + 1/2, v + 1/2): the shifted scene's image is the original's moved
        // by half its side (row 0 is the top: moving v by 1/2 is r / 2 rows either way).
        const Image expected = circularShift(a, r / 2, r / 2);
        int differing = 0;
        double scale = 0;
        for (int y = 0; y < r; ++y)
            for (int x = 0; x < r; ++x) {
                EXPECT_EQ(b.at(x, y, 3), 1.0f);  // tiled: every pixel covered
                for (int c = 0; c < 3; ++c) {
                    scale = std::max(scale, double(expected.at(x, y, c)));
                    // The hits are the same triangles met one tile apart: float rounding of
                    // the coordinates (~1e-7) moves them by far less than 1e-4 of radiance
                    // unless it flips a shadow ray grazing a ridge, which a pixel may do.
                    if (std::abs(b.at(x, y, c) - expected.at(x, y, c)) > 1e-4f) ++differing;
                }
            }
        ASSERT_GT(scale, 0.0);
        // Such flips: at most 2% of the pixels' channels (none in the runs we made).
        EXPECT_LE(differing, 3 * r * r / 50) << "view " << view;
    }
}

class TiledBtfGl : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        package_ = std::make_unique<Package>(test::makeTestPackage());
        renderer_ = std::make_unique<HeadlessRenderer>(*package_);
    }
    static void TearDownTestSuite() {
        renderer_.reset();
        package_.reset();
    }
    static Camera rectified(const Direction& view, int size) {
        ViewSpec v;
        v.theta = view.theta;
        v.phi = view.phi;
        v.rectified = true;
        v.width = v.height = size;
        return makeCamera(package_->info, v);
    }
    static inline std::unique_ptr<Package> package_;
    static inline std::unique_ptr<HeadlessRenderer> renderer_;
};

// The same camera looking at the volume moved by `offset` (u, v, h).
Camera moved(Camera c, const glm::vec3& offset) {
    c.inv_view_proj = glm::translate(glm::mat4(1.0f), offset) * c.inv_view_proj;
    c.view_proj = c.view_proj * glm::translate(glm::mat4(1.0f), -offset);
    return c;
}

float maxDifference(const Image& a, const Image& b) {
    float worst = 0.0f;
    for (size_t i = 0; i < a.data.size(); ++i)
        worst = std::max(worst, std::abs(a.data[i] - b.data[i]));
    return worst;
}

TEST_F(TiledBtfGl, RenderIsTheSameOneTileOver) {
    const int r = package_->info.resolution;
    for (Interpolation interpolation : {Interpolation::Nearest, Interpolation::Full})
        for (float lod : {0.0f, 2.0f}) {
            RenderSettings s;
            s.mode = RenderMode::Btf;
            s.interpolation = interpolation;
            s.lod = lod;
            s.light = direction(30).vector();
            // An oblique view of the set (theta 68, phi 234 degrees: both axes sheared);
            // pixel centres at texel centres, so the shifted lookups, equal up to float
            // rounding, land in the same texels.
            const Camera camera = rectified(direction(50), r);
            const Image a = renderer_->render(camera, s);
            for (const glm::vec3 offset : {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)}) {
                const Image b = renderer_->render(moved(camera, offset), s);
                // the same texels summed in the same order: identical but for rounding
                EXPECT_LT(maxDifference(a, b), 1e-5f) << toString(interpolation) << " lod " << lod;
            }
        }
}

TEST_F(TiledBtfGl, LinearWeightsRunAcrossTheImageBorder) {
    const int r = package_->info.resolution;
    const int w = 4 * r;  // 8 pixels per level-1 texel
    RenderSettings s;
    s.mode = RenderMode::Btf;
    s.interpolation = Interpolation::Nearest;
    s.weight_filter = WeightFilter::Linear;
    s.lod = 1.0f;
    s.light = direction(30).vector();
    // nadir: image x = u, so columns 0 and w - 1 are neighbours across the period's border
    const Image a = renderer_->render(rectified(direction(0), w), s);
    float interior = 0.0f, border = 0.0f;
    for (int y = 0; y < w; ++y)
        for (int c = 0; c < 3; ++c) {
            for (int x = 0; x + 1 < w; ++x)
                interior = std::max(interior, std::abs(a.at(x + 1, y, c) - a.at(x, y, c)));
            border = std::max(border, std::abs(a.at(0, y, c) - a.at(w - 1, y, c)));
        }
    ASSERT_GT(interior, 0.0f);
    // Bilinear steps are 1/8 of a texel difference everywhere, the border's too; clamping at
    // the tile's edge texels made the border a whole texel difference (about 8 times more).
    // 1.5: slack for the largest texel difference meeting the border and not the interior.
    EXPECT_LE(border, 1.5f * interior);
}

}  // namespace
}  // namespace btf
