// The compress stage (synth/compress.h) on BTFs made in code (synth/synthetic_btf.h).
#include "synth/compress.h"
#include "core/error.h"
#include "core/log.h"
#include "core/ycbcr.h"
#include "synth/level_matrix.h"
#include "synth/pca.h"
#include "synth/pyramid.h"
#include "synth/synthetic_btf.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace btf;

namespace {

BtfSettings settings(std::array<int, 3> components, BorderMode border = BorderMode::Average,
                     int passes = 0, MeanMode mean = MeanMode::Direct) {
    BtfSettings s;
    s.components = components;
    s.border = border;
    s.impute_passes = passes;
    s.mean = mean;
    return s;
}

double signalPower(const RawBtf& raw) {
    double sum = 0.0;
    for (float v : raw.rgb) sum += double(v) * v;
    return sum / double(raw.rgb.size());
}

class Compress : public ::testing::Test {
protected:
    void SetUp() override { setLogLevel(LogLevel::Quiet); }
};

}  // namespace

TEST_F(Compress, ExactRankBtfReconstructsFromThatManyComponents) {
    // R = 32: level 0 has 1024 pixels and runs the block Lanczos path.
    const RawBtf raw = syntheticLowRankBtf(32, 3, 11);
    CompressStats stats;
    const CompressedBtf btf = compressBtf(raw, settings({3, 3, 3}), &stats);
    // Rank 3 per level and channel, up to float rounding (relative 6e-8 per value, 4e-15 in
    // power): 1e-11 of the signal power bounds the error with room for the float PCA.
    const double power = signalPower(raw);
    EXPECT_LT(stats.rgb_mse, 1e-11 * power);
    for (int c = 0; c < 3; ++c) EXPECT_LT(stats.image_mse[c], 1e-11 * power);
    for (const LevelChannelStats& s : stats.levels) {
        EXPECT_LE(s.kept, 3);
        EXPECT_LT(s.mse, 1e-11 * power) << "level " << s.level << " channel " << s.channel;
    }
    EXPECT_EQ(stats.levels[0].method, "block-lanczos");
    EXPECT_DOUBLE_EQ(stats.covered_fraction, 1.0);
}

TEST_F(Compress, AskingForMoreThanTheRankGivesTheRank) {
    const RawBtf raw = syntheticLowRankBtf(16, 2, 12);
    CompressStats stats;
    const CompressedBtf btf = compressBtf(raw, settings({9, 7, 5}), &stats);
    for (int k = 0; k < btf.levelCount(); ++k)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(btf.levels[k][c].components(), 2);
    EXPECT_EQ(btf.componentSlots(), (std::array<int, 3>{2, 2, 2}));
    EXPECT_LT(stats.rgb_mse, 1e-11 * signalPower(raw));  // as above
}

TEST_F(Compress, GrayscaleHasNoChromaComponentsAndZeroChromaError) {
    for (const RawBtf& raw :
         {syntheticSurfaceBtf(16, 0.15f, 3, true), syntheticLowRankBtf(16, 4, 13, true)}) {
        CompressStats stats;
        const CompressedBtf btf = compressBtf(raw, settings({8, 4, 4}), &stats);
        for (int k = 0; k < btf.levelCount(); ++k) {
            EXPECT_EQ(btf.levels[k][1].components(), 0);
            EXPECT_EQ(btf.levels[k][2].components(), 0);
            EXPECT_GT(btf.levels[k][0].components(), 0);
        }
        // Exact zeros: Cb = Cr = 0 in every image, and nothing is reconstructed there.
        EXPECT_EQ(stats.image_mse[1], 0.0);
        EXPECT_EQ(stats.image_mse[2], 0.0);
        for (int j = 0; j < kDirectionCount * kDirectionCount; ++j) {
            EXPECT_EQ(btf.mean[size_t(j) * 3 + 1], 0.0f);
            EXPECT_EQ(btf.mean[size_t(j) * 3 + 2], 0.0f);
        }
        for (const LevelChannelStats& s : stats.levels)
            if (s.channel > 0) {
                EXPECT_EQ(s.note, "no variance");
            }
    }
}

TEST_F(Compress, BorderModesOrderAsInTheThesis) {
    // Synthetic stand-in for the thesis's fig. 5.3 (tests/synth/compress_scenes_test.cpp
    // runs the same comparison on the traced stones scene): a shaded bumpy block whose
    // rectified views have empty corners.
    const RawBtf raw = syntheticSurfaceBtf(16, 0.15f, 5);
    const BorderMode modes[4] = {BorderMode::None, BorderMode::Black, BorderMode::Average,
                                 BorderMode::Impute};
    double mse[4];
    for (int m = 0; m < 4; ++m) {
        CompressStats stats;
        compressBtf(raw, settings({8, 2, 2}, modes[m], 2), &stats);
        mse[m] = stats.rgb_mse;
    }
    // The thesis: none is clearly worst, black and average better and nearly equal, more
    // PCA passes no worse than average.
    EXPECT_LT(mse[1], mse[0]);
    EXPECT_LT(mse[2], mse[0]);
    // Imputation minimises the error over all entries, filled ones included, so it is not
    // guaranteed to lower the covered-pixel error; 1% is the spread of the thesis's own
    // black/average/2PCA/3PCA figures (0.0039 .. 0.00388 at 8/2/2).
    EXPECT_LE(mse[3], mse[2] * 1.01);
}

TEST_F(Compress, PartlyCoveredTexelsCountByTheirCoverage) {
    // The empty corners of the rectified views make the coarse levels' border texels partly
    // covered. The coarsest (Gaussian) level has no closed-loop input, so its compression can
    // be set against the plain PCA of the same centred matrix, in the coverage-weighted error
    // the stage minimises (compress.h, "Coverage weighting").
    const RawBtf raw = syntheticSurfaceBtf(16, 0.15f, 5);
    CompressStats stats;
    const CompressedBtf btf = compressBtf(raw, settings({4, 1, 1}), &stats);
    const PyramidShape shape = pyramidShape(raw.resolution);
    const int top = shape.levels() - 1;
    const std::vector<float> coverage = viewCoveragePyramids(raw, shape);
    std::vector<std::array<Eigen::MatrixXf, 3>> matrices;
    buildLevelMatrices(raw, shape, coverage, BorderMode::Average, top, top, {true, false, false},
                       matrices);
    Eigen::MatrixXf x = matrices[0][0];
    const int images = kDirectionCount * kDirectionCount;
    for (int j = 0; j < images; ++j) x.col(j).array() -= btf.mean[size_t(j) * 3];
    PcaOptions options;
    options.components = 4;
    const PcaResult plain = truncatedPca(x, options);
    const Eigen::MatrixXf residual = x - plain.weights * plain.eigen.transpose();
    double sum = 0.0, weight = 0.0, partial = 0.0;
    for (int j = 0; j < images; ++j) {
        const float* cover =
            &coverage[size_t(j / kDirectionCount) * shape.total + shape.offset(top)];
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
            sum += double(cover[i]) * residual(i, j) * residual(i, j);
            weight += cover[i];
            if (cover[i] > 0.0f && cover[i] < 1.0f) partial += 1.0;
        }
    }
    ASSERT_GT(partial, 0.0) << "the test BTF has no partly covered texel";
    const LevelChannelStats& level = stats.levels[size_t(top) * 3];
    // Passes that ran: at least one EM pass after the plain PCA, at most the cap.
    EXPECT_GE(level.passes, 2);
    EXPECT_LE(level.passes, kCoverageWeightPasses);
    // The plain PCA is the first pass and no EM pass raises the weighted error, so the
    // weighted fit can only gain; measured 0.945 of the plain PCA's here. The solvers agree
    // to 1e-9 relative, so 0.98 keeps clear of their noise while a compressor that ignores
    // coverage (ratio 1) fails.
    EXPECT_LT(level.weighted_mse, 0.98 * sum / weight);
}

TEST_F(Compress, FullyCoveredLevelsRunOnePca) {
    // Nothing to weight: the plain PCA, once, at every level.
    const RawBtf raw = syntheticLowRankBtf(16, 3, 14);
    CompressStats stats;
    compressBtf(raw, settings({2, 1, 1}), &stats);
    ASSERT_DOUBLE_EQ(stats.covered_fraction, 1.0);
    for (const LevelChannelStats& s : stats.levels) {
        EXPECT_EQ(s.passes, 1) << "level " << s.level << " channel " << s.channel;
        EXPECT_DOUBLE_EQ(s.weighted_mse, s.mse);  // all weights 1
    }
}

TEST_F(Compress, MeanFitIsReportedAndFinite) {
    const RawBtf raw = syntheticSurfaceBtf(16, 0.15f, 6);
    CompressStats stats;
    const CompressedBtf btf =
        compressBtf(raw, settings({4, 1, 1}, BorderMode::Average, 0, MeanMode::Fit), &stats);
    ASSERT_TRUE(btf.mean_fit.has_value());
    ASSERT_TRUE(stats.fit_mse.has_value());
    ASSERT_TRUE(stats.rgb_mse_fitted.has_value());
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite((*stats.fit_mse)[c]));
    // The fitted mean replaces the exact one: never better than the direct mean by more
    // than float noise (1e-9 relative).
    EXPECT_GE(*stats.rgb_mse_fitted, stats.rgb_mse * (1.0 - 1e-9));
    const auto json = stats.toJson();
    EXPECT_TRUE(json.contains("rgb_mse_fitted_mean"));
    EXPECT_TRUE(json["mean_fit"].contains("mse"));
}

TEST_F(Compress, ReconstructionMatchesTheStatsPass) {
    // reconstructYCbCr is the image the error pass compares: recompute one image's error.
    const RawBtf raw = syntheticSurfaceBtf(16, 0.15f, 8);
    CompressStats stats;
    const CompressedBtf btf = compressBtf(raw, settings({6, 2, 2}), &stats);
    std::vector<float> ycc(16 * 16 * 3);
    double sum = 0.0, count = 0.0;
    for (int view = 0; view < kDirectionCount; ++view)
        for (int light = 0; light < kDirectionCount; light += 7) {
            reconstructYCbCr(btf, view, light, ycc.data());
            const float* rgb = raw.image(view, light);
            const float* mask = raw.viewMask(view);
            for (int p = 0; p < 256; ++p) {
                if (!(mask[p] > 0.0f)) continue;
                const glm::vec3 ref =
                    rgbToYCbCr(glm::vec3(rgb[3 * p], rgb[3 * p + 1], rgb[3 * p + 2]));
                const double d = double(ycc[3 * p]) - ref.x;
                sum += d * d;
                count += 1.0;
            }
        }
    // A twelfth of the lights is a sample of the same error: within a factor of 2.
    EXPECT_GT(sum / count, 0.5 * stats.image_mse[0]);
    EXPECT_LT(sum / count, 2.0 * stats.image_mse[0]);
    // More components never hurt.
    CompressStats more;
    compressBtf(raw, settings({12, 4, 4}), &more);
    EXPECT_LT(more.rgb_mse, stats.rgb_mse);
}

TEST_F(Compress, BadInputIsRefused) {
    RawBtf raw = syntheticLowRankBtf(8, 1, 1);
    // Out-of-range settings are the scene reader's to refuse (tests/core/limits_test.cpp).
    RawBtf nan = raw;
    nan.image(5, 7)[10] = std::nanf("");
    try {
        compressBtf(nan, settings({4, 4, 4}));
        FAIL() << "a NaN was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("view 5 light 7"), std::string::npos) << e.what();
    }
    RawBtf bad_mask = raw;
    bad_mask.mask[3] = 1.5f;
    EXPECT_THROW(compressBtf(bad_mask, settings({4, 4, 4})), Error);
    RawBtf short_rgb = raw;
    short_rgb.rgb.resize(10);
    EXPECT_THROW(compressBtf(short_rgb, settings({4, 4, 4})), Error);
}

TEST_F(Compress, AllEmptyViewsStayFinite) {
    RawBtf raw = syntheticSurfaceBtf(8, 0.15f, 9);
    std::fill(raw.mask.begin(), raw.mask.end(), 0.0f);
    std::fill(raw.rgb.begin(), raw.rgb.end(), 0.0f);
    for (BorderMode border : {BorderMode::None, BorderMode::Average, BorderMode::Impute}) {
        CompressStats stats;
        const CompressedBtf btf = compressBtf(raw, settings({4, 1, 1}, border, 2), &stats);
        EXPECT_EQ(stats.rgb_mse, 0.0);
        EXPECT_EQ(stats.covered_fraction, 0.0);
        for (float m : btf.mean) EXPECT_EQ(m, 0.0f);
        EXPECT_EQ(btf.componentSlots(), (std::array<int, 3>{0, 0, 0}));
    }
}

namespace {

// The level-channels whose matrix has weighted entries (the ones that run EM passes): those
// that ran more than one pass under a fit that never stops early.
std::vector<size_t> weightedLevels(const CompressStats& never_stopping) {
    std::vector<size_t> out;
    for (size_t i = 0; i < never_stopping.levels.size(); ++i)
        if (never_stopping.levels[i].passes > 1) out.push_back(i);
    return out;
}

}  // namespace

TEST_F(Compress, CoveragePassesStopOnceTheyGainLittle) {
    // The convergence test of the coverage-weighted passes (compress.h, "Coverage weighting")
    // on a block with empty corners; `passes` is the number that ran.
    const RawBtf raw = syntheticSurfaceBtf(16, 0.15f, 5);
    const BtfSettings s = settings({4, 1, 1});
    CoverageFit never;  // the fixed count, each pass refined fully
    never.tolerance = -1.0;
    never.warm_steps = kWarmStartMaxSteps;
    CompressStats fixed;
    compressBtf(raw, s, &fixed, never);
    const std::vector<size_t> weighted = weightedLevels(fixed);
    ASSERT_FALSE(weighted.empty()) << "no level has partly covered texels";
    for (size_t i : weighted) EXPECT_EQ(fixed.levels[i].passes, kCoverageWeightPasses);
    // EM never raises the objective, so with tolerance 0 only a pass that gains nothing
    // stops; every weighted level here gains on each pass (a wrong objective stops early).
    CoverageFit zero = never;
    zero.tolerance = 0.0;
    CompressStats all;
    compressBtf(raw, s, &all, zero);
    for (size_t i : weighted) EXPECT_EQ(all.levels[i].passes, kCoverageWeightPasses) << i;
    // No pass gains the whole objective: the first test, after pass 2, stops every level.
    CoverageFit impossible = never;
    impossible.tolerance = 1.0;
    CompressStats two;
    compressBtf(raw, s, &two, impossible);
    for (size_t i : weighted) EXPECT_EQ(two.levels[i].passes, 2) << i;
    // The stage's defaults (stop at kCoverageWeightTolerance, one Krylov step per pass) against
    // the fully refined fixed passes.
    CompressStats fast;
    compressBtf(raw, s, &fast);
    long fast_products = 0, fixed_products = 0;
    for (size_t i = 0; i < fast.levels.size(); ++i) {
        fast_products += fast.levels[i].products;
        fixed_products += fixed.levels[i].products;
        EXPECT_LE(fast.levels[i].passes, kCoverageWeightPasses);
    }
    EXPECT_LT(fast_products, fixed_products);
    // Measured 3e-5 relative apart (the defaults lower). 1e-3 is a tenth of the seed-to-seed
    // spread of traced stones' RGB error, and the plain PCA, without the passes, misses it.
    EXPECT_NEAR(fast.rgb_mse, fixed.rgb_mse, 1e-3 * fixed.rgb_mse);
    CoverageFit plain_fit;
    plain_fit.max_passes = 1;
    CompressStats plain;
    compressBtf(raw, s, &plain, plain_fit);
    EXPECT_GT(plain.rgb_mse, (1.0 + 1e-3) * fixed.rgb_mse);  // measured 1.0037
}
