// The Embree BTF tracer on analytic scenes: the flat Lambert plane, V-groove shadowing,
// coverage of the rectified images, determinism, what is (not) simulated, hard cases.
#include "trace_test_util.h"

#include "core/error.h"
#include "core/math.h"
#include "core/projection.h"
#include "core/relief_map.h"
#include "synth/trace.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

namespace btf {
namespace {

using test::basicScene;
using test::constantTexture;
using test::randomHeights;
using test::vGrooves;

Direction dir(float theta_deg, float phi_deg) {
    return {radians(theta_deg), radians(phi_deg)};
}

bool allFiniteNonNegative(const Image& image) {
    for (float x : image.data)
        if (!std::isfinite(x) || x < 0.0f) return false;
    return true;
}

// --- Flat Lambert plane: L = rho / pi * cos(theta_l) * E0 + ambient, exactly ---------------

TEST(Trace, FlatLambertPlaneIsExact) {
    // A plane at height 0 has no side walls (zero height); a tiled plane has none at any
    // height. (A raised block shows its walls at oblique views, which the formula excludes.)
    for (bool tiled : {false, true}) {
        Scene s = basicScene(Image(9, 9, 1, tiled ? 0.5f : 0.0f), 0.2f, tiled, 16, 1);
        s.diffuse = constantTexture({0.6f, 0.5f, 0.4f, 0.0f});
        s.ambient = constantTexture({0.01f, 0.02f, 0.03f});
        s.light_intensity = 1.5f;
        for (bool shadows : {true, false}) {
            s.shadows = shadows;
            TraceStats stats;
            const RawBtf raw = traceBtf(s, {false, {0, 5, 30, 62, 80}, nullptr}, &stats);
            for (int view : {0, 5, 30, 62, 80}) {
                const float* mask = raw.viewMask(view);
                int covered = 0;
                for (int light = 0; light < kDirectionCount; ++light) {
                    const float cos_l = std::cos(direction(light).theta);
                    const float* image = raw.image(view, light);
                    for (size_t p = 0; p < raw.pixelCount(); ++p) {
                        if (mask[p] == 0.0f) continue;
                        covered += light == 0;
                        const float expected[3] = {0.6f / kPi * cos_l * 1.5f + 0.01f,
                                                   0.5f / kPi * cos_l * 1.5f + 0.02f,
                                                   0.4f / kPi * cos_l * 1.5f + 0.03f};
                        // 1e-6 relative: the shader and this line round differently (a few ulps)
                        for (int c = 0; c < 3; ++c)
                            ASSERT_NEAR(image[p * 3 + c], expected[c], 1e-6f * expected[c])
                                << "view " << view << " light " << light << " pixel " << p;
                    }
                }
                EXPECT_GT(covered, 0) << "view " << view;
            }
            // A flat field cannot shadow itself: no shadow ray is traced.
            EXPECT_EQ(stats.shadow_rays, 0u);
            EXPECT_EQ(stats.primary_rays, 5u * 16 * 16);
        }
    }
}

TEST(Trace, PlaneSceneFileAtDepthZero) {
    // scenes/plane.json: depth 0 (the relief map refuses it; the tracer must not need it).
    const Scene s = loadScene(BTF_SOURCE_DIR "/scenes/plane.json", {"btf.resolution=8"});
    const Tracer tracer(s);
    for (const auto& [view, light] :
         {std::pair{dir(0, 0), dir(40, 10)}, std::pair{dir(85, 200), dir(85, 30)}}) {
        const Image image = tracer.renderImage(view, light);
        const float albedo = s.diffuse.image.data[0];
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                if (image.at(x, y, 3) == 0.0f) continue;
                const float expected = albedo / kPi * std::cos(light.theta);
                EXPECT_NEAR(image.at(x, y, 0), expected, 1e-6f * expected);  // as above
            }
    }
}

// --- V-grooves: closed-form shadowing for a light in the cross-section plane ----------------
//
// Grooves along u of width w = 1 / N and depth d; facet A (left half of a groove) faces +u
// with normal (2 N d, 0, 1) normalized, facet B faces -u. Light l = (sin t, 0, cos t) (phi = 0,
// toward +u). Facet B is lit iff n_B.l > 0 and then fully (toward the light it meets only its
// own ridge). A point of A at groove coordinate x in [0, w/2] is lit iff its ray to the light
// clears the far ridge (x = w, height d):  d (1 - 2 N x) + (w - x) cot t >= d, that is
//     x <= x* = (cot t / N) / (2 N d + cot t).
// Seen from the top (theta_v = 0, pixels uniform in u), the mean radiance is
//     L = rho / pi E0 / 2 * [min(1, 2 N x*) n_A.l + max(n_B.l, 0)].
struct Groove {
    int n;
    float depth;
    float xStar(float t) const {
        const float cot = std::cos(t) / std::sin(t);
        return (cot / float(n)) / (2.0f * float(n) * depth + cot);
    }
    glm::vec3 normalA() const { return glm::normalize(glm::vec3(2.0f * float(n) * depth, 0, 1)); }
    glm::vec3 normalB() const { return glm::normalize(glm::vec3(-2.0f * float(n) * depth, 0, 1)); }
};

TEST(Trace, VGrooveShadowingMatchesClosedForm) {
    constexpr int kGrooves = 2, kPerGroove = 256, kResolution = 256;
    const float rho = 0.5f;
    for (float depth : {0.25f, 0.433f}) {  // facet tilts of 45 and 60 degrees
        const Groove g{kGrooves, depth};
        const Image height = vGrooves(kGrooves, kPerGroove, false);
        Scene s = basicScene(height, depth, false, kResolution, 1);
        const Tracer tracer(s);
        const ReliefMap relief = buildReliefMap(height, depth, false);
        for (float theta : {0.0f, 15.0f, 30.0f, 44.0f, 60.0f, 75.0f, 85.0f}) {
            for (float phi : {0.0f, 180.0f}) {
                const Direction light = dir(theta, phi);
                const glm::vec3 l = light.vector();
                const Image image = tracer.renderImage(dir(0, 0), light);
                // The closed form is written for phi = 0; phi = 180 is its mirror image.
                const glm::vec3 l0 = dir(theta, 0).vector();
                const float x_star = theta == 0.0f ? 1.0f : g.xStar(light.theta);
                double mean = 0.0;
                int checked = 0;
                for (int px = 0; px < kResolution; ++px) {
                    const float u = (float(px) + 0.5f) / kResolution;
                    const float w = 1.0f / kGrooves;
                    float x = u - std::floor(u * kGrooves) * w;
                    if (phi != 0.0f) x = w - x;  // mirrored groove coordinate
                    const bool on_a = x < 0.5f * w;
                    const bool lit = on_a ? x <= x_star : glm::dot(g.normalB(), l0) > 0.0f;
                    // Per pixel, with the shading normal the tracer uses (the relief map's) and
                    // the facet's geometric normal for the horizon test: exact but for the
                    // pixel holding the shadow edge.
                    const glm::vec3 ns = relief.normalAt(u, 0.5f);
                    const glm::vec3 ng = (on_a != (phi != 0.0f)) ? g.normalA() : g.normalB();
                    const float expected = (lit && glm::dot(ng, l) > 0.0f)
                                               ? rho / kPi * std::max(glm::dot(ns, l), 0.0f)
                                               : 0.0f;
                    for (int py = 0; py < kResolution; py += 97) {
                        const float value = image.at(px, py, 0);
                        if (py == 0) mean += value;
                        if (on_a && std::abs(x - x_star) < 1.0f / kResolution) continue;
                        ++checked;
                        // 1e-5 relative + 1e-7: float rounding of the shading
                        ASSERT_NEAR(value, expected, 1e-5f * expected + 1e-7f)
                            << "depth " << depth << " light " << theta << "," << phi << " px "
                            << px;
                    }
                }
                mean /= kResolution;
                const float lit_a = std::min(1.0f, 2.0f * kGrooves * x_star);
                const float closed =
                    rho / kPi * 0.5f *
                    (lit_a * glm::dot(g.normalA(), l0) + std::max(glm::dot(g.normalB(), l0), 0.0f));
                // Tolerance: cells touching a crease (4 of 256 per groove) shade with blended
                // normals, changing max(n.l, 0) by at most 1 there, plus one pixel per facet at
                // the shadow edge: (4 / 256 + 2 kGrooves / R) rho / pi.
                const float tolerance =
                    (4.0f / kPerGroove + 2.0f * kGrooves / kResolution) * rho / kPi;
                EXPECT_NEAR(mean, closed, tolerance)
                    << "depth " << depth << " light " << theta << "," << phi;
                EXPECT_GT(checked, kResolution * 2);  // 3 rows, all but the shadow edge
            }
        }
    }
}

// --- Coverage -------------------------------------------------------------------------------

TEST(Trace, TopViewCoversEveryPixel) {
    for (bool tiled : {false, true}) {
        const Scene s = basicScene(randomHeights(17, 17, 1), 0.3f, tiled, 16, 4);
        const Image image = renderImage(s, dir(0, 0), dir(30, 0));
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x)
                ASSERT_EQ(image.at(x, y, 3), 1.0f) << x << "," << y << " tiled " << tiled;
    }
}

// Is the image point (x, y) on the projection of the block of heights [0, top] (volume units)?
bool insideProjectedBlock(const RectifyingProjection& p, float x, float y, float top,
                          float margin) {
    // Points (u, v, h) with image (x, y): (u, v) = base + (tx, ty) h. Intersect the h-ranges
    // that keep u and v in [0, 1] with [0, top].
    const float bu = (x - p.ox) / p.sx, bv = (y - p.oy) / p.sy;
    float lo = 0.0f, hi = top;
    auto clip = [&](float base, float slope) {
        if (std::abs(slope) < 1e-12f) {
            if (base < -margin || base > 1 + margin) hi = -1;
            return;
        }
        float a = (-margin - base) / slope, b = (1 + margin - base) / slope;
        if (a > b) std::swap(a, b);
        lo = std::max(lo, a);
        hi = std::min(hi, b);
    };
    clip(bu, p.tx);
    clip(bv, p.ty);
    return lo <= hi;
}

TEST(Trace, GrazingViewCoverageIsTheProjectedVolume) {
    constexpr int kR = 32;
    const float depth = 0.1f;
    // A block filled to the top: the covered region is exactly the projected volume.
    // A random field with heights in [0.3, 1]: covered inside the projection of the block
    // of height 0.3 and never outside the projected volume.
    for (bool full : {true, false}) {
        const Image height = full ? Image(9, 9, 1, 1.0f) : randomHeights(9, 9, 2, 0.3f, 1.0f);
        const Scene s = basicScene(height, depth, false, kR, 1);
        const Tracer tracer(s);
        for (float phi : {0.0f, 30.0f, 135.0f, 250.0f}) {
            const Direction view = dir(85, phi);
            const RectifyingProjection p = rectifyingProjection(view.theta, view.phi, depth);
            const Image image = tracer.renderImage(view, dir(20, 0));
            int empty = 0;
            for (int py = 0; py < kR; ++py) {
                for (int px = 0; px < kR; ++px) {
                    const float x = (float(px) + 0.5f) / kR, y = 1.0f - (float(py) + 0.5f) / kR;
                    const bool covered = image.at(px, py, 3) > 0.0f;
                    empty += !covered;
                    // Margins of 1e-3 in u, v (1/30 of a pixel of the 32-px image at this
                    // view, which spans 1 + 1.1 units) keep pixels on the outline out.
                    const bool surely_in =
                        insideProjectedBlock(p, x, y, (full ? 1.0f : 0.3f) * depth, -1e-3f);
                    const bool maybe_in = insideProjectedBlock(p, x, y, depth, 1e-3f);
                    if (surely_in) {
                        EXPECT_TRUE(covered) << "phi " << phi << " pixel " << px << "," << py;
                    }
                    if (!maybe_in) {
                        EXPECT_FALSE(covered) << "phi " << phi << " pixel " << px << "," << py;
                    }
                }
            }
            // Off the axes the projected volume is a hexagon that leaves corners of its
            // bounding box empty; along an axis it is a rectangle filling the image.
            if (std::fmod(phi, 90.0f) != 0.0f) {
                EXPECT_GT(empty, 0) << "phi " << phi;
            } else {
                EXPECT_EQ(empty, full ? 0 : empty) << "phi " << phi;
            }
        }
    }
}

TEST(Trace, TiledGrazingViewHasNoEmptyBorder) {
    const Scene s = basicScene(randomHeights(8, 8, 3), 0.15f, true, 16, 1);
    const Tracer tracer(s);
    for (float phi : {0.0f, 30.0f, 135.0f, 250.0f}) {
        const Image image = tracer.renderImage(dir(85, phi), dir(40, 90));
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x)
                ASSERT_EQ(image.at(x, y, 3), 1.0f) << "phi " << phi << " at " << x << "," << y;
    }
}

// --- Determinism ----------------------------------------------------------------------------

TEST(Trace, ThreadCountDoesNotChangeTheResult) {
    Scene s = basicScene(randomHeights(12, 10, 4), 0.3f, false, 16, 4);
    s.diffuse_model = DiffuseModel::OrenNayar;
    s.diffuse = constantTexture({0.6f, 0.5f, 0.4f, 0.4f});
    s.specular_model = SpecularModel::CookTorrance;
    s.specular = constantTexture({0.04f, 0.04f, 0.04f, 0.3f});
    s.btf.seed = 9;
    const TraceOptions options{false, {0, 17, 50, 80}, nullptr};
    for (int bounces : {0, 2}) {
        s.bounces = bounces;
        s.bounce_samples = 3;
        RawBtf one, two;
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
            one = traceBtf(s, options);
        }
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
            two = traceBtf(s, options);
        }
        ASSERT_EQ(one.rgb.size(), two.rgb.size());
        EXPECT_EQ(std::memcmp(one.rgb.data(), two.rgb.data(), one.rgb.size() * sizeof(float)), 0)
            << "bounces " << bounces;
        EXPECT_EQ(std::memcmp(one.mask.data(), two.mask.data(), one.mask.size() * sizeof(float)),
                  0);
        // A different seed gives a different image (the test can fail).
        if (bounces > 0) {
            Scene other = s;
            other.btf.seed = 10;
            const RawBtf three = traceBtf(other, options);
            EXPECT_NE(std::memcmp(one.rgb.data(), three.rgb.data(), one.rgb.size() * sizeof(float)),
                      0);
        }
    }
}

TEST(Trace, SingleImageEqualsTheBtfImage) {
    Scene s = basicScene(randomHeights(10, 10, 5), 0.25f, false, 16, 4);
    s.bounces = 1;
    s.bounce_samples = 2;
    const Tracer tracer(s);
    const RawBtf raw = tracer.traceBtf({false, {33}, nullptr});
    for (int light : {0, 12, 70}) {
        const Image image = tracer.renderImage(direction(33), direction(light));
        for (size_t p = 0; p < raw.pixelCount(); ++p) {
            for (int c = 0; c < 3; ++c)
                ASSERT_EQ(image.data[p * 4 + c], raw.image(33, light)[p * 3 + c]);
            ASSERT_EQ(image.data[p * 4 + 3], raw.viewMask(33)[p]);
        }
    }
}

TEST(Trace, OwnShadingNormalsEqualTheReliefMaps) {
    // The tracer derives the relief map's slopes itself (no cone ratios); given the full map
    // from buildReliefMap it must render the very same bits.
    for (bool tiled : {false, true}) {
        Scene s = basicScene(randomHeights(11, 9, 12), 0.3f, tiled, 16, 1);
        s.diffuse_model = DiffuseModel::OrenNayar;
        s.specular_model = SpecularModel::BlinnPhong;
        s.specular = constantTexture({0.3f, 0.3f, 0.3f, 20.0f});
        const ReliefMap relief = buildReliefMap(s.height, s.depth, s.tiled);
        const Tracer own(s), given(s, nullptr, &relief);
        for (const auto& [view, light] :
             {std::pair{dir(0, 0), dir(40, 10)}, std::pair{dir(60, 100), dir(20, 300)}}) {
            const Image a = own.renderImage(view, light), b = given.renderImage(view, light);
            EXPECT_EQ(std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)), 0)
                << "tiled " << tiled;
        }
    }
}

// --- Only what the scene calls for ------------------------------------------------------------

TEST(Trace, SimulatesOnlyWhatTheSceneAsksFor) {
    const TraceOptions options{false, {0, 40}, nullptr};
    Scene rough = basicScene(randomHeights(12, 12, 6), 0.3f, false, 8, 1);
    TraceStats with_shadows;
    traceBtf(rough, options, &with_shadows);
    // Shadow tests: by a ray, or by the horizon table and walk (which on a field this small
    // decide them all).
    const auto shadowTests = [](const TraceStats& t) {
        return t.shadow_rays + t.horizon_decisions;
    };
    EXPECT_GT(shadowTests(with_shadows), 0u);
    EXPECT_EQ(with_shadows.bounce_rays, 0u);                               // bounces = 0
    EXPECT_LT(shadowTests(with_shadows), with_shadows.light_evaluations);  // unlit sides skip
    rough.shadows = false;
    TraceStats no_shadows;
    traceBtf(rough, options, &no_shadows);
    EXPECT_EQ(shadowTests(no_shadows), 0u);
    rough.bounces = 1;
    rough.bounce_samples = 2;
    TraceStats bounced;
    traceBtf(rough, options, &bounced);
    EXPECT_GT(bounced.bounce_rays, 0u);

    // Flat: no shadow rays, no bounce rays, and bounces change nothing.
    Scene flat = basicScene(Image(5, 5, 1, 0.7f), 0.3f, false, 8, 1);
    const RawBtf direct = traceBtf(flat, options);
    flat.bounces = 2;
    TraceStats flat_stats;
    const RawBtf bounced_flat = traceBtf(flat, options, &flat_stats);
    EXPECT_EQ(flat_stats.shadow_rays + flat_stats.bounce_rays, 0u);
    EXPECT_EQ(
        std::memcmp(direct.rgb.data(), bounced_flat.rgb.data(), direct.rgb.size() * sizeof(float)),
        0);

    // No diffuse and no specular model: only ambient, no light work at all.
    Scene unlit = basicScene(randomHeights(6, 6, 7), 0.3f, false, 8, 1);
    unlit.diffuse_model = DiffuseModel::None;
    unlit.ambient = constantTexture({0.2f, 0.2f, 0.2f});
    TraceStats unlit_stats;
    const Image image = renderImage(unlit, dir(0, 0), dir(30, 0), &unlit_stats);
    EXPECT_EQ(unlit_stats.shadow_rays + unlit_stats.light_evaluations, 0u);
    EXPECT_FLOAT_EQ(image.at(3, 3, 0), 0.2f);

    // No light (E0 = 0): the same, even with interreflection asked for.
    Scene dark = basicScene(randomHeights(6, 6, 7), 0.3f, false, 8, 1);
    dark.light_intensity = 0.0f;
    dark.bounces = 2;
    TraceStats dark_stats;
    renderImage(dark, dir(0, 0), dir(30, 0), &dark_stats);
    EXPECT_EQ(dark_stats.shadow_rays + dark_stats.bounce_rays + dark_stats.light_evaluations, 0u);
}

// --- Hard cases -----------------------------------------------------------------------------

TEST(Trace, HardCasesStayFiniteAndNonNegative) {
    struct Case {
        const char* what;
        DiffuseModel diffuse;
        SpecularModel specular;
        glm::vec4 td, ts;
        float depth;
        int bounces;
    };
    const std::vector<Case> cases{
        {"sigma = pi/2",
         DiffuseModel::OrenNayar,
         SpecularModel::None,
         {0.8f, 0.8f, 0.8f, 1.5707964f},
         {},
         0.2f,
         1},
        {"m = 1e-4",
         DiffuseModel::Lambert,
         SpecularModel::CookTorrance,
         {0.5f, 0.5f, 0.5f, 0},
         {1, 1, 1, 1e-4f},
         0.2f,
         1},
        {"s = 1e4", DiffuseModel::None, SpecularModel::BlinnPhong, {}, {1, 1, 1, 1e4f}, 0.2f, 1},
        {"depth 0",
         DiffuseModel::OrenNayar,
         SpecularModel::CookTorrance,
         {0.5f, 0.5f, 0.5f, 0.3f},
         {0.04f, 0.04f, 0.04f, 0.3f},
         0.0f,
         1},
        {"depth 50",
         DiffuseModel::OrenNayar,
         SpecularModel::CookTorrance,
         {0.5f, 0.5f, 0.5f, 0.3f},
         {0.04f, 0.04f, 0.04f, 0.3f},
         50.0f,
         1},
    };
    for (bool tiled : {false, true}) {
        for (const Case& c : cases) {
            Scene s = basicScene(randomHeights(8, 8, 8), c.depth, tiled, 8, 2);
            s.diffuse_model = c.diffuse;
            s.specular_model = c.specular;
            s.diffuse = constantTexture({c.td.x, c.td.y, c.td.z, c.td.w});
            s.specular = constantTexture({c.ts.x, c.ts.y, c.ts.z, c.ts.w});
            s.bounces = c.bounces;
            s.bounce_samples = 2;
            const Tracer tracer(s);
            for (float vt : {0.0f, 85.0f, 89.9f})
                for (float lt : {0.0f, 85.0f, 89.9f}) {
                    const Image image = tracer.renderImage(dir(vt, 30), dir(lt, 200));
                    EXPECT_TRUE(allFiniteNonNegative(image))
                        << c.what << " tiled " << tiled << " view " << vt << " light " << lt;
                }
        }
    }
}

TEST(Trace, RefusesBadRequests) {
    const Scene s = basicScene(randomHeights(4, 4, 9), 0.2f, false, 8, 1);
    const Tracer tracer(s);
    EXPECT_THROW(tracer.renderImage(dir(95, 0), dir(0, 0)), Error);
    EXPECT_THROW(tracer.renderImage(dir(0, 0), dir(120, 0)), Error);
    EXPECT_THROW(tracer.traceBtf({false, {81}, nullptr}), Error);
    Scene empty = s;
    empty.ambient = Texture{};
    EXPECT_THROW(Tracer{empty}, Error);
}

}  // namespace
}  // namespace btf
