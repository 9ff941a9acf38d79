// Interreflection: the Monte Carlo estimator converges to a known answer.
//
// Configuration: a tiled V-groove (one groove per tile, constant along v, so its facets are
// infinite strips), Lambert albedo rho, light straight from above (both facets fully lit, no
// shadows), view from the top. With one bounce, the radiance added at a point x of one facet
// is the light its opposite facet B reflects onto it:
//     L1(x) = rho / pi * Int_B L_B(y) (n_x . w)+ dw,   L_B(y) = rho / pi E0 max(n_y . l, 0),
// with n_x, n_y the tracer's shading normals (the relief map's) and the solid angle measured
// on B's geometric facet. Integrating along the strips' length in closed form,
//     Int_-inf^inf dt / (r^2 + t^2)^2 = pi / (2 r^3),
// leaves a 1D integral over B's cross-section:
//     L1(x) = rho / 2 Int_B L_B(s) c_x c_y / r^3 dl,
// c_x = (n_x . d)+, c_y = (-g_B . d)+ for d = y - x in the cross-section plane, r = |d|,
// dl the arc length. That integral is computed here by a fine midpoint rule, independently
// of the tracer's path sampling; the facet B is the only surface x sees (the ridges hide
// the neighbouring grooves, and the rest of the hemisphere escapes, seeing nothing).
#include "trace_test_util.h"

#include "core/math.h"
#include "core/relief_map.h"
#include "synth/trace.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace btf {
namespace {

using test::basicScene;
using test::constantTexture;
using test::vGrooves;

constexpr int kPerGroove = 64;  // samples per period (tiled: the whole tile)
constexpr float kDepth = 0.5f;  // facet slope 2 * depth = 1: 45-degree facets
constexpr float kRho = 0.8f;

// One-bounce radiance at groove coordinate u (height on the mesh), light from straight above.
double oneBounce(const ReliefMap& relief, double u) {
    const bool on_a = u < 0.5;  // facet A descends from the ridge at u = 0 to the bottom
    const auto height = [](double s) { return kDepth * std::abs(2.0 * s - 1.0); };
    const glm::dvec3 nx = glm::dvec3(relief.normalAt(float(u), 0.5f));
    // The opposite facet and its outward geometric normal.
    const double s0 = on_a ? 0.5 : 0.0, s1 = on_a ? 1.0 : 0.5;
    const glm::dvec3 gb = glm::normalize(glm::dvec3(on_a ? -2.0 * kDepth : 2.0 * kDepth, 0.0, 1.0));
    const double arc = std::sqrt(1.0 + 4.0 * kDepth * kDepth);  // dl / ds on a facet
    constexpr int kSteps = 200000;
    double sum = 0.0;
    for (int i = 0; i < kSteps; ++i) {
        const double s = s0 + (s1 - s0) * (i + 0.5) / kSteps;
        const glm::dvec3 d(s - u, 0.0, height(s) - height(u));
        const double r = glm::length(d);
        const double cx = std::max(glm::dot(nx, d), 0.0);
        const double cy = std::max(-glm::dot(gb, d), 0.0);
        const glm::dvec3 ny = glm::dvec3(relief.normalAt(float(s), 0.5f));
        const double radiance_b = kRho / kPi * std::max(ny.z, 0.0);  // l = +z, E0 = 1
        sum += radiance_b * cx * cy / (r * r * r) * arc;
    }
    return 0.5 * kRho * sum * (s1 - s0) / kSteps;
}

Scene grooveScene(int bounces, int samples, uint64_t seed) {
    Scene s = basicScene(vGrooves(1, kPerGroove, true), kDepth, true, 16, 1);
    s.diffuse = constantTexture({kRho, kRho, kRho, 0.0f});
    s.bounces = bounces;
    s.bounce_samples = samples;
    s.btf.seed = seed;
    return s;
}

TEST(Interreflection, OneBounceConvergesToTheQuadrature) {
    constexpr int kR = 16, kSeeds = 4, kSamples = 256;
    const Direction top{0.0f, 0.0f};
    const Image direct = renderImage(grooveScene(0, 1, 0), top, top);
    const ReliefMap relief = buildReliefMap(vGrooves(1, kPerGroove, true), kDepth, true);

    // Per pixel column: kR rows x kSeeds seeds independent estimates of the same value (the
    // groove is constant along v and the view is straight down).
    std::vector<std::vector<double>> estimates(kR);
    for (int seed = 0; seed < kSeeds; ++seed) {
        const Image bounced = renderImage(grooveScene(1, kSamples, uint64_t(seed) + 1), top, top);
        for (int y = 0; y < kR; ++y)
            for (int x = 0; x < kR; ++x)
                estimates[size_t(x)].push_back(double(bounced.at(x, y, 0)) -
                                               double(direct.at(x, y, 0)));
    }
    double total_error = 0.0, total_variance = 0.0, total_expected = 0.0;
    for (int x = 0; x < kR; ++x) {
        const auto& e = estimates[size_t(x)];
        double mean = 0.0;
        for (double v : e) mean += v;
        mean /= double(e.size());
        double var = 0.0;
        for (double v : e) var += (v - mean) * (v - mean);
        var /= double(e.size() - 1);
        const double standard_error = std::sqrt(var / double(e.size()));
        const double expected = oneBounce(relief, (x + 0.5) / kR);
        // 4.5 standard errors: a correct estimator fails one of the 16 columns with
        // probability 16 * 7e-6 ~ 1e-4. The quadrature's own error (midpoint rule, 2e5 steps,
        // integrand singular only at the crease, 1/32 away) is below 1e-6 relative.
        EXPECT_NEAR(mean, expected, 4.5 * standard_error) << "column " << x;
        // The test has power: the standard error is a few percent of the answer at most.
        EXPECT_LT(standard_error, 0.03 * expected) << "column " << x;
        total_error += mean - expected;
        total_variance += standard_error * standard_error;
        total_expected += expected;
    }
    // All columns together: within 4 standard errors of the summed answer, and the answer is
    // not negligible next to the direct light (about 0.18 here).
    EXPECT_LT(std::abs(total_error), 4.0 * std::sqrt(total_variance));
    EXPECT_GT(total_expected / kR, 0.02);
}

TEST(Interreflection, MoreBouncesAddLight) {
    const Direction view{0.0f, 0.0f}, light{radians(30.0f), 0.0f};
    const Image one = renderImage(grooveScene(1, 64, 3), view, light);
    const Image two = renderImage(grooveScene(2, 64, 3), view, light);
    // Bounce 2 reuses bounce 1's directions (same streams), so it only adds: per pixel,
    // two >= one up to float rounding of the sum (1e-6 relative).
    double added = 0.0;
    for (size_t p = 0; p < one.texelCount(); ++p) {
        EXPECT_GE(two.data[p * 4], one.data[p * 4] * (1.0f - 1e-6f));
        added += two.data[p * 4] - one.data[p * 4];
    }
    EXPECT_GT(added, 0.0);
}

}  // namespace
}  // namespace btf
