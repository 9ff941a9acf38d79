// Samplers for interreflection: chi-square tests of every sampler against its pdf, the
// densities' normalization, and the counter-based RNG.
#include "sampling_chi2.h"

#include "core/math.h"
#include "synth/rng.h"
#include "synth/sampling.h"

#include <gtest/gtest.h>

#include <set>

namespace btf {
namespace {

using test::chi2Test;
using test::sidakSignificance;

// Draws per chi-square test: enough that a 2% density error in a cell of ~1000 expected
// draws is a 0.6 sigma shift per cell, which summed over ~500 cells rejects; ~50 ms each.
constexpr int kSamples = 1000000;
// Overall significance of each TEST below (pbrt-v4 and Mitsuba 3 use 0.01 as well).
constexpr double kAlpha = 0.01;

glm::vec3 fromAngles(float theta_deg, float phi_deg) {
    return sphericalDirection(radians(theta_deg), radians(phi_deg));
}

TEST(Chi2, GammaQMatchesKnownValues) {
    // Q(1, x) = exp(-x) exactly; Q(k/2, x/2) for dof k = 2 is the chi-square survival
    // exp(-x/2). Tolerance: the series/continued fraction stop at 1e-15 relative.
    EXPECT_NEAR(test::gammaQ(1.0, 0.5), std::exp(-0.5), 1e-12);
    EXPECT_NEAR(test::gammaQ(1.0, 7.0), std::exp(-7.0), 1e-12);
    // chi-square with 10 dof: the 0.05 critical value is 18.307 (standard tables, 3 decimals,
    // hence the 1e-4 tolerance).
    EXPECT_NEAR(test::gammaQ(5.0, 18.307 / 2.0), 0.05, 1e-4);
}

TEST(Sampling, CosineHemisphereChi2) {
    auto r = chi2Test(
        [](Rng& rng, glm::vec3* w) {
            *w = sampleCosineHemisphere({rng.uniform(), rng.uniform()});
            return true;
        },
        [](const glm::vec3& w) { return cosineHemispherePdf(w); }, kSamples);
    EXPECT_GT(r.p_value, kAlpha) << r.summary;
}

TEST(Sampling, BlinnPhongHalfVectorChi2) {
    const std::vector<float> shininess{0.0f, 1.0f, 8.0f, 40.0f};
    const double alpha = sidakSignificance(kAlpha, int(shininess.size()));
    for (float s : shininess) {
        auto r = chi2Test(
            [s](Rng& rng, glm::vec3* w) {
                *w = sampleBlinnPhongHalfVector({rng.uniform(), rng.uniform()}, s);
                return true;
            },
            [s](const glm::vec3& h) { return blinnPhongHalfVectorPdf(h, s); }, kSamples);
        EXPECT_GT(r.p_value, alpha) << "s = " << s << ": " << r.summary;
    }
}

TEST(Sampling, BeckmannHalfVectorChi2) {
    const std::vector<float> roughness{0.2f, 0.5f, 1.0f};
    const double alpha = sidakSignificance(kAlpha, int(roughness.size()));
    for (float m : roughness) {
        auto r = chi2Test(
            [m](Rng& rng, glm::vec3* w) {
                *w = sampleBeckmannHalfVector({rng.uniform(), rng.uniform()}, m);
                return true;
            },
            [m](const glm::vec3& h) { return beckmannHalfVectorPdf(h, m); }, kSamples);
        EXPECT_GT(r.p_value, alpha) << "m = " << m << ": " << r.summary;
    }
}

struct MixtureCase {
    DiffuseModel diffuse;
    SpecularModel specular;
    glm::vec4 td, ts;
    float theta_o;  // degrees
};

std::vector<MixtureCase> mixtureCases() {
    const glm::vec4 grey(0.5f, 0.5f, 0.5f, 0.3f);
    return {
        {DiffuseModel::Lambert, SpecularModel::None, grey, {}, 30.0f},
        {DiffuseModel::Lambert, SpecularModel::BlinnPhong, grey, {0.3f, 0.3f, 0.3f, 20.0f}, 0.0f},
        {DiffuseModel::Lambert, SpecularModel::BlinnPhong, grey, {0.3f, 0.3f, 0.3f, 20.0f}, 45.0f},
        {DiffuseModel::OrenNayar,
         SpecularModel::CookTorrance,
         grey,
         {0.04f, 0.04f, 0.04f, 0.3f},
         60.0f},
        {DiffuseModel::None, SpecularModel::CookTorrance, {}, {0.9f, 0.8f, 0.7f, 0.25f}, 75.0f},
        {DiffuseModel::None, SpecularModel::BlinnPhong, {}, {1.0f, 1.0f, 1.0f, 5.0f}, 80.0f},
    };
}

TEST(Sampling, LobeMixtureChi2) {
    const auto cases = mixtureCases();
    const double alpha = sidakSignificance(kAlpha, int(cases.size()));
    for (const auto& c : cases) {
        const LobeMixture mixture(c.diffuse, c.specular, c.td, c.ts);
        const glm::vec3 wo = fromAngles(c.theta_o, 20.0f);
        auto r = chi2Test(
            [&](Rng& rng, glm::vec3* w) {
                const float lobe = rng.uniform();
                const glm::vec2 xi(rng.uniform(), rng.uniform());
                return mixture.sample(wo, lobe, xi, w);
            },
            [&](const glm::vec3& wi) { return mixture.pdf(wo, wi); }, kSamples);
        EXPECT_GT(r.p_value, alpha) << "theta_o = " << c.theta_o << ": " << r.summary;
    }
}

// The test must be able to fail: a sampler for one lobe checked against a slightly different
// density is rejected (p far below any significance used above).
TEST(Sampling, Chi2RejectsAWrongDensity) {
    auto wrong_exponent = chi2Test(
        [](Rng& rng, glm::vec3* w) {
            *w = sampleBlinnPhongHalfVector({rng.uniform(), rng.uniform()}, 8.0f);
            return true;
        },
        [](const glm::vec3& h) { return blinnPhongHalfVectorPdf(h, 9.0f); }, kSamples);
    EXPECT_LT(wrong_exponent.p_value, 1e-6) << wrong_exponent.summary;

    // A mixture whose pdf forgets the Jacobian of the reflection (p(h) instead of p(h)/4|wo.h|).
    const LobeMixture mixture(DiffuseModel::None, SpecularModel::CookTorrance, {},
                              {0.5f, 0.5f, 0.5f, 0.4f});
    const glm::vec3 wo = fromAngles(40.0f, 0.0f);
    auto no_jacobian = chi2Test(
        [&](Rng& rng, glm::vec3* w) {
            const float lobe = rng.uniform();
            return mixture.sample(wo, lobe, {rng.uniform(), rng.uniform()}, w);
        },
        [&](const glm::vec3& wi) {
            const glm::vec3 h = glm::normalize(wo + wi);
            return wi.z > 0 ? beckmannHalfVectorPdf(h, 0.4f) * 0.25 : 0.0;
        },
        kSamples);
    EXPECT_LT(no_jacobian.p_value, 1e-6) << no_jacobian.summary;
}

// Integral of a density over the upper hemisphere by the midpoint rule on a fine grid.
double hemisphereIntegral(const std::function<double(const glm::vec3&)>& pdf) {
    constexpr int kTheta = 2000, kPhi = 64;
    double sum = 0.0;
    for (int i = 0; i < kTheta; ++i) {
        const double theta = (i + 0.5) * (0.5 * kPi / kTheta);
        for (int j = 0; j < kPhi; ++j) {
            const double phi = (j + 0.5) * (2 * kPi / kPhi);
            const glm::vec3 w(float(std::sin(theta) * std::cos(phi)),
                              float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)));
            sum += pdf(w) * std::sin(theta);
        }
    }
    return sum * (0.5 * kPi / kTheta) * (2 * kPi / kPhi);
}

TEST(Sampling, HalfVectorDensitiesIntegrateToOne) {
    // Tolerance 1e-3: midpoint rule with 2000 theta steps on lobes at least 0.05 rad wide.
    for (float s : {0.0f, 3.0f, 100.0f})
        EXPECT_NEAR(
            hemisphereIntegral([s](const glm::vec3& h) { return blinnPhongHalfVectorPdf(h, s); }),
            1.0, 1e-3)
            << "s = " << s;
    for (float m : {0.05f, 0.3f, 1.5f})
        EXPECT_NEAR(
            hemisphereIntegral([m](const glm::vec3& h) { return beckmannHalfVectorPdf(h, m); }),
            1.0, 1e-3)
            << "m = " << m;
    EXPECT_NEAR(hemisphereIntegral(cosineHemispherePdf), 1.0, 1e-3);
}

TEST(Sampling, ExtremeParametersStayFinite) {
    Rng rng(3, 0, 0, 0, 0);
    const glm::vec3 wo = fromAngles(89.9f, 0.0f);
    for (int i = 0; i < 10000; ++i) {
        const glm::vec2 xi(rng.uniform(), rng.uniform());
        for (const auto& [model, exponent] : {std::pair{SpecularModel::CookTorrance, 1e-4f},
                                              std::pair{SpecularModel::BlinnPhong, 1e4f},
                                              std::pair{SpecularModel::CookTorrance, 0.0f}}) {
            const LobeMixture mixture(DiffuseModel::OrenNayar, model, {0.5f, 0.5f, 0.5f, 1.5708f},
                                      {0.5f, 0.5f, 0.5f, exponent});
            glm::vec3 wi;
            if (!mixture.sample(wo, rng.uniform(), xi, &wi)) continue;
            const float p = mixture.pdf(wo, wi);
            ASSERT_TRUE(std::isfinite(p) && p > 0.0f) << "pdf " << p;
            ASSERT_TRUE(std::isfinite(wi.x) && std::isfinite(wi.y) && std::isfinite(wi.z));
            ASSERT_NEAR(glm::length(wi), 1.0f, 1e-4f);  // float rounding of a reflection
        }
    }
}

TEST(Sampling, FrameIsOrthonormal) {
    Rng rng(5, 0, 0, 0, 0);
    for (int i = 0; i < 1000; ++i) {
        glm::vec3 n = sampleCosineHemisphere({rng.uniform(), rng.uniform()});
        if (i % 2) n.z = -n.z;  // both hemispheres (the branch of Duff et al.)
        const Frame f = Frame::fromNormal(n);
        // 1e-5: a few float roundings of unit-length products
        EXPECT_NEAR(glm::dot(f.s, f.t), 0.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(f.s, f.n), 0.0f, 1e-5f);
        EXPECT_NEAR(glm::length(f.s), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::length(f.t), 1.0f, 1e-5f);
        const glm::vec3 w(0.3f, -0.4f, 0.866f);
        const glm::vec3 back = f.toLocal(f.toWorld(w));
        EXPECT_NEAR(glm::length(back - w), 0.0f, 1e-5f);
    }
}

TEST(Rng, StreamsAreDeterministicAndDistinct) {
    Rng a(7, 1, 2, 3, 4), b(7, 1, 2, 3, 4);
    for (int i = 0; i < 100; ++i) EXPECT_EQ(a.uniform(), b.uniform());
    // Changing any key component changes the stream.
    std::set<uint64_t> keys;
    for (uint64_t s = 0; s < 3; ++s)
        for (uint64_t v = 0; v < 3; ++v)
            for (uint64_t p = 0; p < 3; ++p)
                for (uint64_t q = 0; q < 3; ++q)
                    for (uint64_t r = 0; r < 3; ++r) keys.insert(Rng(s, v, p, q, r).key());
    EXPECT_EQ(keys.size(), 243u);
}

TEST(Rng, UniformIsUniform) {
    Rng rng(11, 0, 0, 0, 0);
    constexpr int kBins = 101, kDraws = 1010000;
    std::vector<double> counts(kBins, 0.0);
    for (int i = 0; i < kDraws; ++i) {
        const float x = rng.uniform();
        ASSERT_GE(x, 0.0f);
        ASSERT_LT(x, 1.0f);
        counts[std::min(kBins - 1, int(x * kBins))] += 1;
    }
    double chi2 = 0;
    const double e = double(kDraws) / kBins;
    for (double c : counts) chi2 += (c - e) * (c - e) / e;
    EXPECT_GT(test::gammaQ(0.5 * (kBins - 1), 0.5 * chi2), kAlpha) << "chi2 = " << chi2;
}

}  // namespace
}  // namespace btf
