// A chi-square goodness-of-fit test for direction samplers, in the manner of pbrt-v4's
// bsdfs_test.cpp and Mitsuba 3's chi2 module: draw many directions, histogram them on an odd
// (theta, phi) grid, integrate the claimed density over every cell, pool the cells whose
// expected count is too low for the chi-square approximation, and turn the statistic into a
// p-value with the regularized upper incomplete gamma function.
#pragma once

#include "core/math.h"
#include "synth/rng.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace btf::test {

// Regularized upper incomplete gamma Q(a, x) = Gamma(a, x) / Gamma(a): the series for P
// below x = a + 1, the modified Lentz continued fraction above (where each converges fast).
inline double gammaQ(double a, double x) {
    if (x <= 0.0) return 1.0;
    const double log_prefix = -x + a * std::log(x) - std::lgamma(a);
    if (x < a + 1.0) {
        double term = 1.0 / a, sum = term;
        for (int n = 1; n < 100000; ++n) {
            term *= x / (a + n);
            sum += term;
            if (std::abs(term) < std::abs(sum) * 1e-15) break;
        }
        return std::max(0.0, 1.0 - sum * std::exp(log_prefix));
    }
    constexpr double kTiny = 1e-300;
    double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
    for (int i = 1; i < 100000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < kTiny) d = kTiny;
        c = b + an / c;
        if (std::abs(c) < kTiny) c = kTiny;
        d = 1.0 / d;
        const double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1.0) < 1e-15) break;
    }
    return std::exp(log_prefix) * h;
}

// Per-test significance after the Sidak correction for `test_count` independent tests, so
// the chance that a correct sampler fails any of them stays `alpha`.
inline double sidakSignificance(double alpha, int test_count) {
    return 1.0 - std::pow(1.0 - alpha, 1.0 / test_count);
}

struct Chi2Result {
    double statistic = 0;
    int dof = 0;
    double p_value = 0;
    std::string summary;
};

// sampler(rng, &w) returns false for a rejected draw (counted in the "rejected" cell, whose
// expected count is n_samples times one minus the integral of pdf over the hemisphere).
// Grid over the upper hemisphere: theta in [0, pi/2] x phi in [0, 2 pi).
inline Chi2Result chi2Test(const std::function<bool(Rng&, glm::vec3*)>& sampler,
                           const std::function<double(const glm::vec3&)>& pdf, int n_samples,
                           int n_theta = 17, int n_phi = 33, uint64_t seed = 1) {
    const int cells = n_theta * n_phi;
    std::vector<double> observed(cells + 1, 0.0), expected(cells + 1, 0.0);
    Rng rng(seed, 0, 0, 0, 0);
    for (int i = 0; i < n_samples; ++i) {
        glm::vec3 w;
        if (!sampler(rng, &w)) {
            observed[cells] += 1;
            continue;
        }
        float theta, phi;
        sphericalAngles(glm::normalize(w), theta, phi);
        int ti = std::min(n_theta - 1, int(theta / (0.5 * kPi) * n_theta));
        int pi = std::min(n_phi - 1, int(phi / (2.0 * kPi) * n_phi));
        if (theta > 0.5 * kPi) ti = -1;  // below the horizon: no cell expects it
        if (ti < 0) {
            observed[cells] += 1e9;  // impossible draw: make the test fail loudly
            continue;
        }
        observed[ti * n_phi + pi] += 1;
    }
    // 6-point Gauss-Legendre per cell side of pdf * sin(theta) dtheta dphi: exact for
    // polynomials of degree 11, so the lobes used here (angular widths >= 5 degrees, cells of
    // 5.3 x 11 degrees) integrate to better than 1e-6 relative, far below the sqrt(N)
    // counting noise. Its nodes avoid the cell edges, where the horizon (cos = 0 rounding to a
    // tiny negative float) would wrongly read a zero density.
    constexpr int kNodes = 6;
    constexpr double kNode[kNodes] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                      0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
    constexpr double kWeight[kNodes] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                        0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
    const double dt = 0.5 * kPi / n_theta, dp = 2.0 * kPi / n_phi;
    double total = 0.0;
    for (int ti = 0; ti < n_theta; ++ti) {
        for (int pi = 0; pi < n_phi; ++pi) {
            double sum = 0.0;
            for (int a = 0; a < kNodes; ++a) {
                const double theta = (ti + 0.5 + 0.5 * kNode[a]) * dt;
                for (int b = 0; b < kNodes; ++b) {
                    const double phi = (pi + 0.5 + 0.5 * kNode[b]) * dp;
                    const glm::vec3 w(float(std::sin(theta) * std::cos(phi)),
                                      float(std::sin(theta) * std::sin(phi)),
                                      float(std::cos(theta)));
                    sum += kWeight[a] * kWeight[b] * pdf(w) * std::sin(theta);
                }
            }
            const double integral = sum * (0.5 * dt) * (0.5 * dp);
            expected[ti * n_phi + pi] = integral * n_samples;
            total += integral;
        }
    }
    expected[cells] = std::max(0.0, 1.0 - total) * n_samples;

    // Pool every cell expecting fewer than 5 draws (the chi-square approximation's rule of
    // thumb) into one; if the pool is still below 5, merge it with the smallest other cell.
    std::vector<std::pair<double, double>> kept;  // (expected, observed)
    double pool_e = 0, pool_o = 0;
    for (int i = 0; i <= cells; ++i) {
        if (expected[i] < 5.0) {
            pool_e += expected[i];
            pool_o += observed[i];
        } else {
            kept.emplace_back(expected[i], observed[i]);
        }
    }
    Chi2Result result;
    if (pool_e > 0 && pool_e < 5.0 && !kept.empty()) {
        auto smallest = std::min_element(kept.begin(), kept.end());
        smallest->first += pool_e;
        smallest->second += pool_o;
    } else if (pool_e >= 5.0) {
        kept.emplace_back(pool_e, pool_o);
    } else if (pool_o > 0) {
        result.p_value = 0;  // draws where the density says none can be
        result.summary = "draws in cells of zero expected count: " + std::to_string(pool_o);
        return result;
    }
    for (const auto& [e, o] : kept) result.statistic += (o - e) * (o - e) / e;
    result.dof = int(kept.size()) - 1;
    result.p_value = gammaQ(0.5 * result.dof, 0.5 * result.statistic);
    std::ostringstream s;
    s << "chi2 = " << result.statistic << ", dof = " << result.dof << ", p = " << result.p_value
      << ", accepted = " << (1.0 - observed[cells] / n_samples) << " (expected " << total << ")";
    result.summary = s.str();
    return result;
}

}  // namespace btf::test
