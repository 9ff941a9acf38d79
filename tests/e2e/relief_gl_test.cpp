// GL relief renderer (runtime/relief_renderer.h, headless EGL on Mesa) against the Embree
// tracer (synth/trace.h renderImage) in the same rectified framing, on the analytic scenes
// plane and vgroove; plus the plane's closed form.
#include "core/math.h"
#include "core/scene.h"
#include "gl_compare.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "synth/trace.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace btf {
namespace {

struct Pair {
    float view_theta, view_phi, light_theta, light_phi;  // degrees
};

// A spread over the hemisphere, grazing ones included (85 degrees is the set's last ring).
const std::vector<Pair> kPairs = {
    {0, 0, 0, 0},       {17, 30, 34, 90},   {34, 60, 51, 210}, {51, 135, 68, 20},
    {68, 200, 17, 300}, {85, 300, 85, 150}, {30, 0, 60, 180},  {60, 90, 30, 270},
};

struct Fixture {
    Scene scene;
    std::unique_ptr<HeadlessRenderer> gl;
    std::unique_ptr<Tracer> tracer;
};

// One sample per pixel at its centre (btf.spp = 1), as the GL renderer takes it.
Fixture load(const std::string& scene_file) {
    Fixture f;
    f.scene = loadScene(test::sourcePath(scene_file), {"btf.spp=1"});
    f.gl = std::make_unique<HeadlessRenderer>(surfacePackage(f.scene));
    f.tracer = std::make_unique<Tracer>(f.scene);
    return f;
}

test::ImageComparison comparePair(Fixture& f, const Pair& p, Image* gl_image = nullptr) {
    ViewSpec view;
    view.theta = radians(p.view_theta);
    view.phi = radians(p.view_phi);
    view.rectified = true;
    view.width = view.height = f.scene.btf.resolution;
    RenderSettings settings;
    settings.mode = RenderMode::Relief;
    settings.light = sphericalDirection(radians(p.light_theta), radians(p.light_phi));
    const Camera camera = makeCamera(f.gl->textures().info(), view);
    const Image gl = f.gl->render(camera, settings);
    const Image embree = f.tracer->renderImage(
        Direction{view.theta, view.phi}, Direction{radians(p.light_theta), radians(p.light_phi)});
    if (gl_image) *gl_image = gl;
    return test::compareImages(gl, embree);
}

TEST(ReliefGl, PlaneMatchesEmbreeAndTheClosedForm) {
    Fixture f = load("scenes/plane.json");
    for (const Pair& p : kPairs) {
        Image gl;
        const test::ImageComparison c = comparePair(f, p, &gl);
        SCOPED_TRACE(testing::Message() << "view " << p.view_theta << "," << p.view_phi << " light "
                                        << p.light_theta << "," << p.light_phi << ": " << c.text());
        std::printf("plane view %g,%g light %g,%g: %s\n", p.view_theta, p.view_phi, p.light_theta,
                    p.light_phi, c.text().c_str());
        // depth 0: every ray meets the plane, in both renderers
        EXPECT_EQ(c.coverage_agree, c.pixels);
        EXPECT_EQ(c.both_covered, c.pixels);
        // Lambert albedo 0.5, E0 1, no ambient: L = 0.5 / pi cos(theta_l). Both evaluate the
        // same float formula on normals (0, 0, 1): float rounding only (1e-6 of L ~ 0.16).
        const float expected = 0.5f / kPi * std::cos(radians(p.light_theta));
        EXPECT_LT(c.max_error, 1e-6);
        for (int y = 0; y < gl.height; ++y)
            for (int x = 0; x < gl.width; ++x) ASSERT_NEAR(gl.at(x, y, 1), expected, 1e-6f);
    }
}

TEST(ReliefGl, VGrooveMatchesEmbree) {
    Fixture f = load("scenes/vgroove.json");
    const auto dir = test::tempDir("relief_gl_vgroove");
    int shadowed_pairs = 0;
    for (const Pair& p : kPairs) {
        Image gl;
        const test::ImageComparison c = comparePair(f, p, &gl);
        writeImage(
            dir / ("vgroove_" + std::to_string(int(p.view_theta)) + "_" +
                   std::to_string(int(p.view_phi)) + "_" + std::to_string(int(p.light_theta)) +
                   "_" + std::to_string(int(p.light_phi)) + ".png"),
            gl);
        // Shadowed or unlit facets: pixels far below the brightest one. Without them the
        // comparison would not exercise the shadow rays.
        float brightest = 0.0f;
        int dark = 0;
        for (size_t t = 0; t < gl.texelCount(); ++t)
            brightest = std::max(brightest, gl.data[t * 4]);
        for (size_t t = 0; t < gl.texelCount(); ++t) dark += gl.data[t * 4] < 0.1f * brightest;
        if (dark > 0 && brightest > 0.0f) ++shadowed_pairs;
        SCOPED_TRACE(testing::Message() << "view " << p.view_theta << "," << p.view_phi << " light "
                                        << p.light_theta << "," << p.light_phi << ": " << c.text());
        std::printf("vgroove view %g,%g light %g,%g: %s\n", p.view_theta, p.view_phi, p.light_theta,
                    p.light_phi, c.text().c_str());
        // a tiled surface covers every pixel in both
        EXPECT_EQ(c.both_covered, c.pixels);
        EXPECT_GE(c.psnr(), 40.0);
    }
    // Two pairs with tiled images framed as one period (core/projection.h tiledProjection):
    // at view 51,135 light 68,20 the period's pixels all land on facets facing away from
    // the light (both renderers black), which the projected-box framing sampled differently.
    EXPECT_GE(shadowed_pairs, 2);
}

}  // namespace
}  // namespace btf

namespace btf {
namespace {

// Small stones (32^2 images): steep stone flanks, Oren-Nayar + Cook-Torrance, ambient,
// shadows; non-tiled (side walls) and tiled. The btf-check targets: median PSNR >= 40
// dB, coverage agreement >= 99.5% per pair away from grazing views (theta < 80 degrees).
// The tiled map has 60 samples, not 64: with 64, every pixel centre of the theta = 0 image
// falls exactly on a sample column (u = (2 col + 1) / 64), where the tracer's shadow-ray
// origin, lifted along one incident triangle's normal, can end inside a concave neighbour
// (shadows under a vertical light: reported to synth/trace.cpp's owner); the GL renderer lifts
// straight up in that case. Off the vertices both agree.
void stonesAgainstEmbree(bool tiled) {
    Fixture f;
    f.scene = loadScene(test::sourcePath("scenes/stones.json"),
                        {"btf.spp=1", tiled ? "height.size=60" : "height.size=64",
                         "btf.resolution=32", std::string("tiled=") + (tiled ? "true" : "false")});
    f.gl = std::make_unique<HeadlessRenderer>(surfacePackage(f.scene));
    f.tracer = std::make_unique<Tracer>(f.scene);
    std::vector<double> psnr;
    for (const Pair& p : kPairs) {
        const test::ImageComparison c = comparePair(f, p);
        std::printf("stones%s view %g,%g light %g,%g: %s\n", tiled ? " tiled" : "", p.view_theta,
                    p.view_phi, p.light_theta, p.light_phi, c.text().c_str());
        psnr.push_back(c.psnr());
        if (p.view_theta < 80.0f) {
            EXPECT_GE(c.agreement(), 0.995) << c.text();
        }
    }
    std::sort(psnr.begin(), psnr.end());
    EXPECT_GE(psnr[psnr.size() / 2], 40.0);
}

TEST(ReliefGl, SmallStonesMatchEmbree) {
    stonesAgainstEmbree(false);
}
TEST(ReliefGl, SmallTiledStonesMatchEmbree) {
    stonesAgainstEmbree(true);
}

}  // namespace
}  // namespace btf
