// Blinn-Phong fit of the mean ABRDF (synth/mean_fit.h, thesis eq. 3.12).
#include "synth/mean_fit.h"
#include "core/directions.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace btf;

namespace {

std::vector<float> table(const MeanFit& fit) {
    return evalMeanFitTable(fit);
}

}  // namespace

TEST(MeanFit, RecoversTheParametersOfAModelMean) {
    for (float s : {1.0f, 20.0f, 300.0f}) {  // 300 is off the start grid (powers of two)
        MeanFit truth;
        truth.ka = {0.02f, 0.001f, -0.003f};
        truth.kd = {0.3f, -0.02f, 0.05f};
        truth.ks = {0.2f, 0.01f, 0.004f};
        truth.shininess = s;
        const MeanFitResult r = fitMean(table(truth));
        // A noise-free model is fitted to float rounding of its values (~1e-8): MSE 1e-12
        // leaves room for LM's stopping tolerance.
        for (int c = 0; c < 3; ++c) EXPECT_LT(r.mse[c], 1e-12) << "s " << s;
        EXPECT_NEAR(r.fit.shininess, s, 1e-3f * s);  // 0.1%: LM's xtol is sqrt(eps)
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(r.fit.kd[c], truth.kd[c], 1e-4f);
            EXPECT_NEAR(r.fit.ks[c], truth.ks[c], 1e-4f + 1e-3f * std::abs(truth.ks[c]));
        }
    }
}

TEST(MeanFit, BackReflectionIsFittedBadlyButFinitely) {
    // A mean that peaks when light and view coincide (back-reflection, thesis fig. 5.4 left):
    // Blinn-Phong can only put highlights in the mirror direction.
    std::vector<float> mean(size_t(kDirectionCount) * kDirectionCount * 3);
    for (int v = 0; v < kDirectionCount; ++v)
        for (int l = 0; l < kDirectionCount; ++l) {
            const float back = std::pow(
                std::max(glm::dot(direction(v).vector(), direction(l).vector()), 0.0f), 8.0f);
            const float value = 0.1f * direction(l).vector().z + 0.3f * back;
            float* m = &mean[(size_t(v) * kDirectionCount + l) * 3];
            m[0] = value;
            m[1] = 0.1f * value;
            m[2] = -0.05f * value;
        }
    const MeanFitResult r = fitMean(mean);
    EXPECT_GT(r.mse[0], 1e-5);  // it cannot represent this: a real error is reported
    EXPECT_TRUE(std::isfinite(r.fit.shininess));
    EXPECT_GE(r.fit.shininess, kMinFitShininess);
    EXPECT_LE(r.fit.shininess, kMaxFitShininess);
    for (int c = 0; c < 3; ++c) {
        EXPECT_TRUE(std::isfinite(r.fit.ka[c]) && std::isfinite(r.fit.kd[c]) &&
                    std::isfinite(r.fit.ks[c]));
        EXPECT_TRUE(std::isfinite(r.mse[c]));
    }
    // Still better than the best constant (the mean of the data), which LM starts above.
    double mu = 0.0, var = 0.0;
    for (size_t j = 0; j < mean.size(); j += 3) mu += mean[j];
    mu /= double(mean.size() / 3);
    for (size_t j = 0; j < mean.size(); j += 3) var += (mean[j] - mu) * (mean[j] - mu);
    EXPECT_LT(r.mse[0], var / double(mean.size() / 3));
}

TEST(MeanFit, ConstantAndZeroMeansStayFinite) {
    for (float value : {0.0f, 0.25f}) {
        const std::vector<float> mean(size_t(kDirectionCount) * kDirectionCount * 3, value);
        const MeanFitResult r = fitMean(mean);
        for (int c = 0; c < 3; ++c) {
            EXPECT_LT(r.mse[c], 1e-12);  // a constant is ka alone
            EXPECT_TRUE(std::isfinite(r.fit.ks[c]));
        }
        EXPECT_TRUE(std::isfinite(r.fit.shininess));
    }
}

TEST(MeanFit, EvalClampsBelowTheHorizon) {
    MeanFit fit;
    fit.ka = glm::vec3(0.1f);
    fit.kd = glm::vec3(1.0f);
    fit.ks = glm::vec3(1.0f);
    fit.shininess = 10.0f;
    // Light below the horizon: no diffuse term; l = -v: the half vector falls back to n.
    const glm::vec3 below = evalMeanFit(fit, glm::vec3(0.0f, 0.6f, -0.8f), glm::vec3(0, 0, 1));
    EXPECT_TRUE(std::isfinite(below.x));
    const glm::vec3 opposite =
        evalMeanFit(fit, glm::vec3(1.0f, 0.0f, 0.0f), glm::vec3(-1.0f, 0.0f, 0.0f));
    EXPECT_FLOAT_EQ(opposite.x, 0.1f + 0.0f + 1.0f);  // n.l = 0, n.h = 1
}
