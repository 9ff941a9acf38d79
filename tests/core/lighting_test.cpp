// Tests of the shared lighting models (shaders/lighting.glsl compiled as C++ through
// core/lighting.h): analytic values, reciprocity, energy, and a sweep of random and
// adversarial inputs that must all give finite, non-negative radiance.
#include "core/lighting.h"
#include "core/math.h"

#include "random_directions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>

namespace btf {
namespace {

using glm::vec3;
using glm::vec4;

constexpr double kPiD = 3.14159265358979323846;

// Orthonormal tangent basis (t, b) for a unit normal n: Duff et al. 2017, "Building an
// Orthonormal Basis, Revisited" (JCGT 6(1)).
void tangentBasis(const vec3& n, vec3& t, vec3& b) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float c = n.x * n.y * a;
    t = vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
    b = vec3(c, sign + n.y * n.y * a, -n.y);
}

// Unit direction at polar angle theta from n and azimuth phi around it (radians).
vec3 directionAround(const vec3& n, float theta, float phi) {
    vec3 t, b;
    tangentBasis(n, t, b);
    const float s = std::sin(theta);
    return glm::normalize(t * (s * std::cos(phi)) + b * (s * std::sin(phi)) + n * std::cos(theta));
}

using test::randomUnit;

// A direction in the hemisphere around n with n.w >= min_cos.
vec3 randomHemisphere(std::mt19937& rng, const vec3& n, float min_cos) {
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    const float cos_theta = min_cos + (1.0f - min_cos) * uniform(rng);
    return directionAround(n, std::acos(cos_theta), 2.0f * kPi * uniform(rng));
}

std::string describe(const vec3& w) {
    std::ostringstream out;
    out.precision(9);
    out << "(" << w.x << ", " << w.y << ", " << w.z << ")";
    return out.str();
}

// Relative difference with a floor: |a - b| / max(|a|, |b|, floor).
double relativeDifference(double a, double b, double floor) {
    return std::abs(a - b) / std::max({std::abs(a), std::abs(b), floor});
}

TEST(Lighting, LambertIsRhoOverPiTimesCosine) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    for (int i = 0; i < 10000; ++i) {
        const vec3 n = randomUnit(rng);
        const vec3 l = randomHemisphere(rng, n, 0.0f);
        const vec3 v = randomUnit(rng);
        const vec4 td(uniform(rng), uniform(rng), uniform(rng), uniform(rng));
        const vec3 r = glsl::diffuseReflectance(DIFFUSE_LAMBERT, n, l, v, td);
        const double cos_l = double(n.x) * l.x + double(n.y) * l.y + double(n.z) * l.z;
        for (int c = 0; c < 3; ++c) {
            const double expected = double(td[c]) / kPiD * std::max(cos_l, 0.0);
            // float evaluation of n.l (3 products, 2 sums) and two products: a few float ulps
            // (6e-8 each) relative, plus 1e-7 absolute for the rounding of n.l near 0
            EXPECT_NEAR(r[c], expected, 1e-6 * expected + 1e-7)
                << "n " << describe(n) << " l " << describe(l);
        }
        // below the horizon: no light at all
        const vec3 below = -l;
        EXPECT_EQ(glsl::diffuseReflectance(DIFFUSE_LAMBERT, n, below, v, td), vec3(0.0f));
    }
}

TEST(Lighting, OrenNayarWithZeroSigmaIsLambert) {
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    for (int i = 0; i < 10000; ++i) {
        const vec3 n = randomUnit(rng);
        const vec3 l = randomUnit(rng);
        const vec3 v = randomUnit(rng);
        const vec4 td(uniform(rng), uniform(rng), uniform(rng), 0.0f);
        const vec3 lambert = glsl::diffuseReflectance(DIFFUSE_LAMBERT, n, l, v, td);
        const vec3 oren_nayar = glsl::diffuseReflectance(DIFFUSE_OREN_NAYAR, n, l, v, td);
        for (int c = 0; c < 3; ++c) {
            // sigma = 0 gives A = 1, B = 0 exactly; allow 2 float ulps for a compiler that
            // orders the products differently
            EXPECT_NEAR(oren_nayar[c], lambert[c], 2.4e-7 * lambert[c]);
        }
    }
}

// Oren & Nayar 1994, qualitative model (thesis eq. 2.4) with angles, in double precision:
// rho / pi cos(theta_l) (A + B max(0, cos(phi_v - phi_l)) sin(theta_+) tan(theta_-)).
double orenNayarWithAngles(double rho, double sigma, double theta_l, double phi_l, double theta_v,
                           double phi_v) {
    const double s2 = sigma * sigma;
    const double a = 1.0 - 0.5 * s2 / (s2 + 0.33);
    const double b = 0.45 * s2 / (s2 + 0.09);
    const double theta_plus = std::max(theta_l, theta_v);
    const double theta_minus = std::min(theta_l, theta_v);
    return rho / kPiD * std::cos(theta_l) *
           (a + b * std::max(0.0, std::cos(phi_v - phi_l)) * std::sin(theta_plus) *
                    std::tan(theta_minus));
}

TEST(Lighting, OrenNayarMatchesTheAngleForm) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    const vec3 n(0.0f, 0.0f, 1.0f);
    for (int i = 0; i < 10000; ++i) {
        // cos >= 0.02 keeps tan(theta_-) <= 50, where float and double agree to a few ulps
        const float theta_l = std::acos(0.02f + 0.98f * uniform(rng));
        const float theta_v = std::acos(0.02f + 0.98f * uniform(rng));
        const float phi_l = 2.0f * kPi * uniform(rng);
        const float phi_v = 2.0f * kPi * uniform(rng);
        const float sigma = 0.5f * kPi * uniform(rng);
        const vec3 l = sphericalDirection(theta_l, phi_l);
        const vec3 v = sphericalDirection(theta_v, phi_v);
        const vec3 r =
            glsl::diffuseReflectance(DIFFUSE_OREN_NAYAR, n, l, v, vec4(1.0f, 1.0f, 1.0f, sigma));
        const double expected = orenNayarWithAngles(1.0, sigma, theta_l, phi_l, theta_v, phi_v);
        // float direction vectors (6e-8 relative per component) through ~20 operations, and
        // tan(theta_-) amplifying cosine rounding by up to 1 / cos^2 near the floor: 1e-5
        EXPECT_LT(relativeDifference(r.x, expected, 1e-6), 1e-5)
            << "theta_l " << theta_l << " theta_v " << theta_v << " sigma " << sigma;
    }
}

TEST(Lighting, OrenNayarBackScattersMoreThanLambert) {
    // Rough surfaces look brighter when lit from behind the viewer (the full moon is a disc):
    // with l = v at 60 degrees, the B term adds B sin(60) tan(60) = 1.5 B.
    const vec3 n(0.0f, 0.0f, 1.0f);
    const vec3 w = sphericalDirection(radians(60.0f), 0.3f);
    const vec4 td(1.0f, 1.0f, 1.0f, 0.5f);
    const float lambert = glsl::diffuseReflectance(DIFFUSE_LAMBERT, n, w, w, td).x;
    const float oren_nayar = glsl::diffuseReflectance(DIFFUSE_OREN_NAYAR, n, w, w, td).x;
    const double expected = orenNayarWithAngles(1.0, 0.5, radians(60.0f), 0.3, radians(60.0f), 0.3);
    EXPECT_GT(oren_nayar, lambert);
    // float vs double on a well-conditioned configuration: 1e-6
    EXPECT_LT(relativeDifference(oren_nayar, expected, 0.0), 1e-6);
}

// Cook & Torrance 1982 with Beckmann D, Schlick F, V-cavity G in double precision, written
// from the thesis formulas (eq. 2.9-2.12) with the 1982 denominator pi (n.l)(n.v), times n.l.
double cookTorranceReference(const vec3& n, const vec3& l, const vec3& v, double f0, double m) {
    const glm::dvec3 nd(n), ld(l), vd(v);
    const glm::dvec3 h = glm::normalize(ld + vd);
    const double nl = glm::dot(nd, ld), nv = glm::dot(nd, vd), nh = glm::dot(nd, h);
    const double vh = glm::dot(vd, h);
    const double tan2 = (1.0 - nh * nh) / (nh * nh);
    const double d = std::exp(-tan2 / (m * m)) / (m * m * std::pow(nh, 4.0));
    const double f = f0 + (1.0 - f0) * std::pow(1.0 - vh, 5.0);
    const double g = std::min({1.0, 2.0 * nh * nv / vh, 2.0 * nh * nl / vh});
    return f * d * g / (kPiD * nl * nv) * nl;
}

TEST(Lighting, CookTorranceMatchesReference) {
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    double worst = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const vec3 n = randomUnit(rng);
        const vec3 l = randomHemisphere(rng, n, 0.05f);
        const vec3 v = randomHemisphere(rng, n, 0.05f);
        const float f0 = uniform(rng);
        const float m = 0.05f + 0.95f * uniform(rng);
        const float r =
            glsl::specularReflectance(SPECULAR_COOK_TORRANCE, n, l, v, vec4(f0, f0, f0, m)).x;
        const double expected = cookTorranceReference(n, l, v, f0, m);
        // float inputs (6e-8) amplified by the exponent tan^2 / m^2 (<= ~400 where D is not
        // negligible) give ~3e-5 relative; the floor 1e-6 covers results that underflow
        // toward 0 in the exponential tail
        const double diff = relativeDifference(r, expected, 1e-6);
        worst = std::max(worst, diff);
        ASSERT_LT(diff, 1e-4) << "n " << describe(n) << " l " << describe(l) << " v " << describe(v)
                              << " f0 " << f0 << " m " << m;
    }
    std::printf("Cook-Torrance vs double reference: max relative difference %.3g\n", worst);
}

TEST(Lighting, BlinnPhongMatchesReference) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    for (int i = 0; i < 20000; ++i) {
        const vec3 n = randomUnit(rng);
        const vec3 l = randomHemisphere(rng, n, 0.0f);
        const vec3 v = randomHemisphere(rng, n, 0.0f);
        const float ks = uniform(rng);
        const float s = std::pow(10.0f, 3.0f * uniform(rng));
        const float r =
            glsl::specularReflectance(SPECULAR_BLINN_PHONG, n, l, v, vec4(ks, ks, ks, s)).x;
        const glm::dvec3 h = glm::normalize(glm::dvec3(l) + glm::dvec3(v));
        const double expected = ks * std::pow(std::max(glm::dot(glm::dvec3(n), h), 0.0), double(s));
        // (n.h)^s amplifies the float rounding of n.h (~1e-7 relative) by s <= 1000: 1e-4
        // relative; the floor 1e-6 covers results far down the lobe's tail
        EXPECT_LT(relativeDifference(r, expected, 1e-6), 1e-4) << "s " << s;
    }
}

TEST(Lighting, CookTorranceStaysFiniteAtGrazingView) {
    // As n.v -> 0 with the light fixed, G ~ 2 (n.h)(n.v) / (v.h) cancels the 1 / (n.v) of
    // eq. 2.9: the reflectance tends to F D 2 (n.h) / (pi (v.h)) at the horizon.
    const vec3 n(0.0f, 0.0f, 1.0f);
    const vec3 l = sphericalDirection(radians(40.0f), 0.0f);
    const vec4 ts(0.04f, 0.04f, 0.04f, 0.5f);
    const glm::dvec3 v_limit(-1.0, 0.0, 0.0);  // theta_v = 90 degrees, opposite the light
    const glm::dvec3 h = glm::normalize(glm::dvec3(l) + v_limit);
    const double nh = h.z, vh = glm::dot(v_limit, h), m = 0.5;
    const double d = std::exp(-(1.0 - nh * nh) / (nh * nh * m * m)) / (m * m * std::pow(nh, 4.0));
    const double f = 0.04 + 0.96 * std::pow(1.0 - vh, 5.0);
    const double limit = f * d * 2.0 * nh / (kPiD * vh);

    // exactly on the horizon: the limit itself; float rounding of h: 1e-5
    const float at_horizon =
        glsl::specularReflectance(SPECULAR_COOK_TORRANCE, n, l, vec3(-1, 0, 0), ts).x;
    EXPECT_LT(relativeDifference(at_horizon, limit, 0.0), 1e-5);
    // approaching it: continuous, converging linearly (h turns by ~n.v / 2 radians)
    for (float cos_v : {1e-3f, 1e-5f, 1e-7f}) {
        const vec3 v(-std::sqrt(1.0f - cos_v * cos_v), 0.0f, cos_v);
        const float r = glsl::specularReflectance(SPECULAR_COOK_TORRANCE, n, l, v, ts).x;
        EXPECT_TRUE(std::isfinite(r));
        // 3 n.v: the slope of the relative change measured here is ~1.9 per unit n.v;
        // 1e-5 for float rounding as above
        EXPECT_LT(relativeDifference(r, limit, 0.0), 3.0 * cos_v + 1e-5) << "n.v " << cos_v;
    }
    // just below the horizon: fully masked
    const vec3 below(-1.0f, 0.0f, -1e-4f);
    EXPECT_EQ(glsl::specularReflectance(SPECULAR_COOK_TORRANCE, n, l, glm::normalize(below), ts),
              vec3(0.0f));
}

// f_r(l -> v) = reflectance / (n.l): the BRDF with the cosine divided out.
float brdf(int diffuse, int specular, const vec3& n, const vec3& l, const vec3& v, const vec4& td,
           const vec4& ts) {
    const vec3 r = glsl::diffuseReflectance(diffuse, n, l, v, td) +
                   glsl::specularReflectance(specular, n, l, v, ts);
    return r.x / glm::dot(n, l);
}

TEST(Lighting, BaseBrdfsAreReciprocal) {
    std::mt19937 rng(6);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    struct Model {
        const char* name;
        int diffuse, specular;
    };
    const Model models[] = {{"lambert", DIFFUSE_LAMBERT, SPECULAR_NONE},
                            {"oren-nayar", DIFFUSE_OREN_NAYAR, SPECULAR_NONE},
                            {"cook-torrance", DIFFUSE_NONE, SPECULAR_COOK_TORRANCE}};
    for (const Model& model : models) {
        double worst = 0.0;
        for (int i = 0; i < 20000; ++i) {
            const vec3 n = randomUnit(rng);
            // cos >= 1e-2 stays clear of the Cook-Torrance cosine floor (1e-4), which is
            // applied to n.v only and so is not symmetric
            const vec3 l = randomHemisphere(rng, n, 1e-2f);
            const vec3 v = randomHemisphere(rng, n, 1e-2f);
            const vec4 td(uniform(rng), 0.0f, 0.0f, 0.5f * kPi * uniform(rng));
            const vec4 ts(uniform(rng), 0.0f, 0.0f, 1e-2f + uniform(rng));
            const float forward = brdf(model.diffuse, model.specular, n, l, v, td, ts);
            const float backward = brdf(model.diffuse, model.specular, n, v, l, td, ts);
            // Swapping l and v gives bit-identical h, n.h, F, D; the two orders differ by the
            // rounding of the last few products and divisions (~10 float ulps = 1.2e-6); the
            // floor 1e-20 ignores values that underflow in D's tail.
            const double diff = relativeDifference(forward, backward, 1e-20);
            worst = std::max(worst, diff);
            ASSERT_LT(diff, 1e-5) << model.name << " n " << describe(n) << " l " << describe(l)
                                  << " v " << describe(v);
        }
        std::printf("%s reciprocity: max relative difference %.3g\n", model.name, worst);
    }
}

TEST(Lighting, BlinnPhongThesisFormIsSymmetricInRadianceNotInBrdf) {
    // Thesis eq. 2.7 divides the lobe by n.l, so its f_r is not reciprocal:
    // f_r(l -> v) / f_r(v -> l) = (n.v) / (n.l), while the reflectance ks (n.h)^s is symmetric.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    for (int i = 0; i < 20000; ++i) {
        const vec3 n = randomUnit(rng);
        const vec3 l = randomHemisphere(rng, n, 1e-2f);
        const vec3 v = randomHemisphere(rng, n, 1e-2f);
        const vec4 ts(uniform(rng), 0.0f, 0.0f, 1.0f + 100.0f * uniform(rng));
        const float forward = glsl::specularReflectance(SPECULAR_BLINN_PHONG, n, l, v, ts).x;
        const float backward = glsl::specularReflectance(SPECULAR_BLINN_PHONG, n, v, l, ts).x;
        // identical operations on commuted sums: equal to float rounding (1e-6 relative)
        EXPECT_LT(relativeDifference(forward, backward, 1e-20), 1e-6);
        const double ratio =
            double(brdf(DIFFUSE_NONE, SPECULAR_BLINN_PHONG, n, l, v, vec4(0), ts)) /
            double(brdf(DIFFUSE_NONE, SPECULAR_BLINN_PHONG, n, v, l, vec4(0), ts));
        if (forward > 1e-20f) {
            // a ratio of two cosines in float: 1e-5
            EXPECT_LT(relativeDifference(ratio, glm::dot(n, v) / glm::dot(n, l), 0.0), 1e-5);
        }
    }
}

// Directional albedo int f_r(l -> v) (n.v) dw_v by the midpoint rule over (mu = cos theta_v,
// phi_v) on an n_mu x 2 n_mu grid (n = z), for rho = 1.
double directionalAlbedo(int diffuse_model, float sigma, float theta_l, int n_mu) {
    const vec3 n(0.0f, 0.0f, 1.0f);
    const vec3 l = sphericalDirection(theta_l, 0.0f);
    const vec4 td(1.0f, 1.0f, 1.0f, sigma);
    const int n_phi = 2 * n_mu;
    double sum = 0.0;
    for (int i = 0; i < n_mu; ++i) {
        const float mu = (float(i) + 0.5f) / float(n_mu);
        const float sin_theta = std::sqrt(1.0f - mu * mu);
        for (int j = 0; j < n_phi; ++j) {
            const float phi = 2.0f * kPi * (float(j) + 0.5f) / float(n_phi);
            const vec3 v(sin_theta * std::cos(phi), sin_theta * std::sin(phi), mu);
            const vec3 r = glsl::diffuseReflectance(diffuse_model, n, l, v, td);
            sum += double(r.x) / double(l.z) * double(mu);
        }
    }
    // d omega = d mu d phi
    return sum * (1.0 / n_mu) * (2.0 * kPiD / n_phi);
}

// Oren-Nayar's directional albedo rises with theta_l towards its grazing limit A + B / 2:
// at theta_l = 90 degrees sin(theta_+) = 1 and tan(theta_-) = tan(theta_v), so the B term
// integrates to (B / pi) * int max(0, cos phi) dphi * int sin^2 theta d theta = B / 2.
double orenNayarGrazingAlbedo(double sigma) {
    const double s2 = sigma * sigma;
    return 1.0 - 0.5 * s2 / (s2 + 0.33) + 0.5 * 0.45 * s2 / (s2 + 0.09);
}

// Quadrature: midpoint rule on 256 x 512 cells. For Lambert the integrand (rho / pi) mu is
// linear in mu, so the rule is exact and the result is 1 up to float rounding of the cell
// centres (1e-6). Oren-Nayar's integrand has kinks (theta_v = theta_l, cos(phi) = 0), where
// the midpoint rule's error is O(h^2) ~ 1e-5; 1e-4 is the allowance.
constexpr int kAlbedoCells = 256;
constexpr double kAlbedoTolerance = 1e-4;
const float kAlbedoAngles[] = {0.0f, 20.0f, 40.0f, 60.0f, 75.0f, 85.0f, 89.0f, 89.9f};

TEST(Lighting, LambertAlbedoIsOne) {
    for (float theta_deg : kAlbedoAngles) {
        const double albedo =
            directionalAlbedo(DIFFUSE_LAMBERT, 0.0f, radians(theta_deg), kAlbedoCells);
        EXPECT_NEAR(albedo, 1.0, 1e-6) << "theta_l " << theta_deg;
    }
}

TEST(Lighting, OrenNayarAlbedoIsAtMostOneForSigmaAboveOneThird) {
    // A + B / 2 <= 1 exactly when sigma^2 >= 0.02925 / 0.275, sigma >= 0.326: there the
    // qualitative model conserves energy at every incidence.
    double worst = 0.0;
    for (float sigma : {0.33f, 0.5f, 1.0f, 0.5f * kPi}) {
        for (float theta_deg : kAlbedoAngles) {
            const double albedo =
                directionalAlbedo(DIFFUSE_OREN_NAYAR, sigma, radians(theta_deg), kAlbedoCells);
            EXPECT_LE(albedo, 1.0 + kAlbedoTolerance)
                << "theta_l " << theta_deg << " sigma " << sigma;
            // the A term alone integrates to A; the back-scattering term only adds
            const double s2 = double(sigma) * sigma;
            EXPECT_GE(albedo, 1.0 - 0.5 * s2 / (s2 + 0.33) - kAlbedoTolerance);
            worst = std::max(worst, albedo);
        }
    }
    std::printf("Oren-Nayar, sigma >= 0.33: max directional albedo %.6f (rho = 1)\n", worst);
}

TEST(Lighting, OrenNayarAlbedoIsBoundedByItsGrazingLimit) {
    // The qualitative model of Oren & Nayar 1994 is not energy conserving for small sigma:
    // A + B / 2 exceeds 1 for 0 < sigma < 0.326 (by up to 1.5% at sigma ~ 0.2), so the
    // reflected energy of light near grazing incidence exceeds the incident energy. This is
    // the model, not its evaluation (the thesis's unnormalized azimuth term exceeds 1 too);
    // the test pins the bound so any change to the model shows here.
    double worst = 0.0;
    for (float sigma : {0.05f, 0.1f, 0.2f, 0.25f, 0.33f, 0.5f, 1.0f, 0.5f * kPi}) {
        const double bound = std::max(1.0, orenNayarGrazingAlbedo(sigma));
        double previous = 0.0;
        for (float theta_deg : kAlbedoAngles) {
            const double albedo =
                directionalAlbedo(DIFFUSE_OREN_NAYAR, sigma, radians(theta_deg), kAlbedoCells);
            EXPECT_LE(albedo, bound + kAlbedoTolerance)
                << "theta_l " << theta_deg << " sigma " << sigma;
            // rising with theta_l towards the grazing limit
            EXPECT_GE(albedo, previous - kAlbedoTolerance) << "theta_l " << theta_deg;
            previous = albedo;
            worst = std::max(worst, albedo);
        }
        // at 89.9 degrees the limit is reached to within the quadrature tolerance and the
        // O(0.1 degree) distance from the horizon (measured: 1e-4 at sigma = 0.25)
        EXPECT_NEAR(previous, orenNayarGrazingAlbedo(sigma), 1e-3) << "sigma " << sigma;
    }
    std::printf("Oren-Nayar, all sigma: max directional albedo %.6f (rho = 1)\n", worst);
}

// Every model combination, over >= 1e6 random and adversarial inputs: finite and >= 0.
TEST(Lighting, SweepGivesFiniteNonNegativeRadiance) {
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    auto logUniform = [&](float lo, float hi) { return lo * std::pow(hi / lo, uniform(rng)); };
    // Polar angle from n: uniform up to 90 degrees, exactly 90 (where float cos is -4e-8),
    // within 1e-6 rad of the horizon on either side, or below the horizon.
    auto polar = [&]() {
        switch (rng() % 6) {
            case 0:
                return 0.5f * kPi;
            case 1:
                return 0.5f * kPi - 1e-6f * uniform(rng);
            case 2:
                return 0.5f * kPi + 1e-6f * uniform(rng);
            case 3:
                return kPi * uniform(rng);
            case 4:
                return 0.0f;
            default:
                return 0.5f * kPi * uniform(rng);
        }
    };
    // 1e6 inputs with parameters in range (5 of every 6) and 2e5 out of range
    const int kInputs = 1'200'000;
    long checked = 0;
    for (int i = 0; i < kInputs; ++i) {
        const vec3 n = (i % 4 == 0) ? vec3(0.0f, 0.0f, 1.0f) : randomUnit(rng);
        const vec3 l = directionAround(n, polar(), 2.0f * kPi * uniform(rng));
        vec3 v;
        switch (i % 8) {
            case 0:
                v = -l;
                break;  // h undefined
            case 1:
                v = glm::reflect(-l, n);
                break;  // h = n, the peak
            case 2:
                v = l;
                break;  // back-scattering
            case 3:     // opposite azimuth, 1e-7 above the horizon: |l + v| -> 0 when l grazes
                v = glm::normalize(glm::dot(n, l) * n - l + 1e-7f * n);
                break;
            case 4: {  // n.h = 0: v.n = -l.n
                vec3 t, b;
                tangentBasis(n, t, b);
                const float phi = 2.0f * kPi * uniform(rng);
                const float sin_l = glm::length(l - glm::dot(n, l) * n);
                v = glm::normalize((t * std::cos(phi) + b * std::sin(phi)) * sin_l -
                                   n * glm::dot(n, l));
                break;
            }
            default:
                v = directionAround(n, polar(), 2.0f * kPi * uniform(rng));
                break;
        }
        // parameter regime: extremes, random in range, or (p = 5) out of range, where
        // negative values must count as 0 and m, s, sigma beyond their ranges stay finite
        const int p = i % 6;
        auto outOfRange = [&](float lo, float hi) { return lo + (hi - lo) * uniform(rng); };
        const float m = p == 0   ? 1e-4f
                        : p == 1 ? 1.0f
                        : p == 5 ? outOfRange(-1.0f, 10.0f)
                                 : logUniform(1e-4f, 1.0f);
        const float s = p == 0   ? 1e4f
                        : p == 1 ? 1.0f
                        : p == 5 ? outOfRange(-10.0f, 1e5f)
                                 : logUniform(1.0f, 1e4f);
        const float sigma = p == 0   ? 0.5f * kPi
                            : p == 1 ? 0.0f
                            : p == 5 ? outOfRange(-kPi, kPi)
                                     : 0.5f * kPi * uniform(rng);
        const float f0 = p == 0   ? 1.0f
                         : p == 1 ? 0.0f
                         : p == 5 ? outOfRange(-2.0f, 2.0f)
                                  : uniform(rng);
        const float colour_lo = p == 5 ? -2.0f : 0.0f;
        const vec3 ta(p == 5 ? outOfRange(-1.0f, 1.0f) : 0.1f * uniform(rng));
        const vec4 td(outOfRange(colour_lo, 1.0f), outOfRange(colour_lo, 1.0f),
                      outOfRange(colour_lo, 1.0f), sigma);
        const float e0 = p == 0 ? 1.0f : p == 5 ? outOfRange(-1.0f, 10.0f) : 4.0f * uniform(rng);
        for (int diffuse = DIFFUSE_NONE; diffuse <= DIFFUSE_OREN_NAYAR; ++diffuse) {
            for (int specular = SPECULAR_NONE; specular <= SPECULAR_COOK_TORRANCE; ++specular) {
                const vec4 ts(outOfRange(colour_lo, 1.0f), outOfRange(colour_lo, 1.0f), f0,
                              specular == SPECULAR_BLINN_PHONG ? s : m);
                const vec3 radiance = glsl::shade(diffuse, specular, n, l, v, ta, td, ts, e0);
                for (int c = 0; c < 3; ++c) {
                    ASSERT_TRUE(std::isfinite(radiance[c]) && radiance[c] >= 0.0f)
                        << "diffuse " << diffuse << " specular " << specular << " n " << describe(n)
                        << " l " << describe(l) << " v " << describe(v) << " td.w " << td.w
                        << " ts.w " << ts.w << " -> " << radiance[c];
                }
                ++checked;
            }
        }
    }
    EXPECT_EQ(checked, 9L * kInputs);
}

}  // namespace
}  // namespace btf
