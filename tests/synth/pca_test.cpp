// Truncated PCA (synth/pca.h): exactness on low-rank data, rank deficiency, agreement of
// Spectra with a dense solver, determinism.
#include "synth/pca.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace btf;

namespace {

// P x D with singular values sigma_i = decay^i (i < rank), random orthonormal factors.
Eigen::MatrixXf spectrumMatrix(int p, int d, int rank, double decay, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    Eigen::MatrixXd a(p, rank), b(d, rank);
    for (int i = 0; i < a.size(); ++i) a.data()[i] = normal(rng);
    for (int i = 0; i < b.size(); ++i) b.data()[i] = normal(rng);
    const Eigen::MatrixXd qa = Eigen::HouseholderQR<Eigen::MatrixXd>(a).householderQ() *
                               Eigen::MatrixXd::Identity(p, rank);
    const Eigen::MatrixXd qb = Eigen::HouseholderQR<Eigen::MatrixXd>(b).householderQ() *
                               Eigen::MatrixXd::Identity(d, rank);
    Eigen::VectorXd sigma(rank);
    for (int i = 0; i < rank; ++i) sigma[i] = 10.0 * std::pow(decay, i);
    return (qa * sigma.asDiagonal() * qb.transpose()).cast<float>();
}

double relativeResidual(const Eigen::MatrixXf& x, const PcaResult& pca) {
    Eigen::MatrixXd r = x.cast<double>();
    if (pca.components() > 0)
        r -= pca.weights.cast<double>() * pca.eigen.cast<double>().transpose();
    return r.squaredNorm() / x.cast<double>().squaredNorm();
}

double largestPrincipalAngle(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
    // sin of the largest angle = norm of the part of b outside span(a) (both orthonormal).
    // The sine form is accurate for small angles, where acos of the cosines is not.
    const Eigen::MatrixXd ad = a.cast<double>(), bd = b.cast<double>();
    const Eigen::MatrixXd outside = bd - ad * (ad.transpose() * bd);
    const double sine = Eigen::JacobiSVD<Eigen::MatrixXd>(outside).singularValues()(0);
    return std::asin(std::min(1.0, sine));
}

}  // namespace

TEST(Pca, ExactRankReconstructsExactlyWithEverySolver) {
    // Auto takes the block Lanczos path at this size.
    const Eigen::MatrixXf x = spectrumMatrix(700, 900, 5, 0.5, 1);
    for (PcaMethod method : {PcaMethod::Auto, PcaMethod::MatrixFree, PcaMethod::BlockLanczos,
                             PcaMethod::GramSpectra, PcaMethod::Dense}) {
        PcaOptions options;
        options.components = 5;
        options.method = method;
        const PcaResult pca = truncatedPca(x, options);
        ASSERT_EQ(pca.components(), 5) << pcaMethodName(method);
        // The data are rank 5 up to float rounding of its entries (relative 6e-8, so 4e-15 in
        // squared norm); the float eigen-ABRDFs and weights add rounding of the same order
        // per entry: 1e-12 relative squared error leaves room for both.
        EXPECT_LT(relativeResidual(x, pca), 1e-12) << pcaMethodName(method);
        // Orthonormal eigen-ABRDFs (float rounding over 900 entries: 1e-5).
        const Eigen::MatrixXd gram =
            pca.eigen.cast<double>().transpose() * pca.eigen.cast<double>();
        EXPECT_LT((gram - Eigen::MatrixXd::Identity(5, 5)).cwiseAbs().maxCoeff(), 1e-5);
    }
}

TEST(Pca, MoreComponentsThanRankGivesTheRank) {
    for (auto [p, d] : {std::pair{700, 900}, std::pair{900, 700}, std::pair{40, 300}}) {
        const Eigen::MatrixXf x = spectrumMatrix(p, d, 3, 0.7, 2);
        PcaOptions options;
        options.components = 12;
        const PcaResult pca = truncatedPca(x, options);
        EXPECT_EQ(pca.components(), 3) << p << " x " << d << " " << pcaMethodName(pca.method);
        EXPECT_LT(relativeResidual(x, pca), 1e-12);  // as above
    }
}

TEST(Pca, ZeroVarianceGivesNoComponentsAndNoFailure) {
    const Eigen::MatrixXf zero = Eigen::MatrixXf::Zero(600, 800);
    for (PcaMethod method :
         {PcaMethod::Auto, PcaMethod::MatrixFree, PcaMethod::BlockLanczos, PcaMethod::Dense}) {
        PcaOptions options;
        options.components = 4;
        options.method = method;
        const PcaResult pca = truncatedPca(zero, options);
        EXPECT_EQ(pca.components(), 0);
        EXPECT_EQ(pca.weights.rows(), 600);
        EXPECT_EQ(pca.eigen.rows(), 800);
        EXPECT_EQ(pca.note, "no variance");
        EXPECT_EQ(pca.matrix_products, 0);  // no solver work at all
    }
    PcaOptions none;
    none.components = 0;
    EXPECT_EQ(truncatedPca(spectrumMatrix(50, 60, 4, 0.5, 3), none).components(), 0);
}

TEST(Pca, SpectraSubspaceAgreesWithDenseSolver) {
    // Rank-60 data with a decaying spectrum: the leading 8-dimensional subspace is well
    // separated (sigma_8 / sigma_9 = 1 / 0.6).
    Eigen::MatrixXf x = spectrumMatrix(800, 1000, 60, 0.6, 4);
    for (PcaMethod method :
         {PcaMethod::MatrixFree, PcaMethod::BlockLanczos, PcaMethod::GramSpectra}) {
        PcaOptions options;
        options.components = 8;
        options.method = method;
        const PcaResult spectra = truncatedPca(x, options);
        options.method = PcaMethod::Dense;
        const PcaResult dense = truncatedPca(x, options);
        ASSERT_EQ(spectra.components(), 8);
        ASSERT_EQ(dense.components(), 8);
        // Both bases are float: rounding of 6e-8 per entry tilts a subspace by about that
        // much (7e-9 rad measured); the gap sigma_8^2 / sigma_9^2 = 2.8 hardly amplifies it.
        // 1e-6 rad leaves room for other data and is far below any real disagreement.
        EXPECT_LT(largestPrincipalAngle(spectra.eigen, dense.eigen), 1e-6) << pcaMethodName(method);
        for (int j = 0; j < 8; ++j)  // eigenvalues to Spectra's tolerance (1e-9)
            EXPECT_NEAR(spectra.eigenvalues[j], dense.eigenvalues[j], 1e-7 * dense.eigenvalues[0]);
        EXPECT_NEAR(relativeResidual(x, spectra), relativeResidual(x, dense), 1e-7);
    }
}

TEST(Pca, WeightsAreProjectionsOnTheEigenAbrdfs) {
    const Eigen::MatrixXf x = spectrumMatrix(520, 600, 30, 0.8, 5);
    PcaOptions options;
    options.components = 6;
    const PcaResult pca = truncatedPca(x, options);
    const Eigen::MatrixXd expected = x.cast<double>() * pca.eigen.cast<double>();
    // float product of 600 terms: 1e-5 of the weights' scale.
    EXPECT_LT((pca.weights.cast<double>() - expected).cwiseAbs().maxCoeff(),
              1e-5 * expected.cwiseAbs().maxCoeff());
}

TEST(Pca, ResultDoesNotDependOnThreadCount) {
    const Eigen::MatrixXf x = spectrumMatrix(600, 700, 40, 0.8, 6);
    PcaOptions options;
    options.components = 6;
    PcaResult one, two;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        one = truncatedPca(x, options);
    }
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
        two = truncatedPca(x, options);
    }
    ASSERT_EQ(one.components(), two.components());
    EXPECT_TRUE(one.eigen == two.eigen);  // bit for bit
    EXPECT_TRUE(one.weights == two.weights);
}

namespace {

// The coverage-weighted fit of compress.cpp on a synthetic problem: a slowly decaying spectrum
// (the 12th and 13th singular values 3% apart, which slows any solver) with outliers (a tenth of
// the entries, weight 0.05 .. 0.95, values off by noise of 3x the data's scale, like a border
// texel's filling) and EM for weighted low-rank approximation: each pass
// sets the weighted entries to c x + (1 - c) W E^T of the previous pass and redoes the PCA.
struct EmRun {
    double weighted_error = 0.0;  // sum c (x - W E^T)^2 / sum c after the last pass
    long later_products = 0;      // operator products (per vector) of passes 2..N
    long later_data_passes = 0;   // and the passes over the matrix they took
    std::string later_method;
};

EmRun weightedEm(int p, int d, int components, int passes, bool warm) {
    Eigen::MatrixXf data = spectrumMatrix(p, d, 80, 0.97, 11);
    std::mt19937 rng(12);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    std::normal_distribution<float> normal;
    std::vector<Eigen::Index> rows, cols;
    std::vector<float> weight;
    const float scale = 3.0f * std::sqrt(data.squaredNorm() / float(data.size()));
    for (Eigen::Index j = 0; j < d; ++j)
        for (Eigen::Index i = 0; i < p; ++i)
            if (uniform(rng) < 0.1f) {
                rows.push_back(i);
                cols.push_back(j);
                weight.push_back(0.05f + 0.9f * uniform(rng));
                data(i, j) += scale * normal(rng);
            }
    Eigen::MatrixXf x = data;
    PcaOptions options;
    options.components = components;
    options.method = PcaMethod::MatrixFree;
    PcaResult pca;
    EmRun run;
    for (int pass = 0; pass < passes; ++pass) {
        options.warm_start = warm && pass > 0 ? &pca : nullptr;
        PcaResult next = truncatedPca(x, options);
        pca = std::move(next);
        if (pass > 0) {
            run.later_products += pca.matrix_products;
            run.later_data_passes += pca.data_passes;
            run.later_method = pcaMethodName(pca.method);
        }
        for (size_t e = 0; e < rows.size(); ++e) {
            const float fit = pca.weights.row(rows[e]).dot(pca.eigen.row(cols[e]));
            x(rows[e], cols[e]) = weight[e] * data(rows[e], cols[e]) + (1.0f - weight[e]) * fit;
        }
    }
    const Eigen::MatrixXd residual =
        data.cast<double>() - pca.weights.cast<double>() * pca.eigen.cast<double>().transpose();
    double sum = residual.squaredNorm(), total = double(data.size());
    for (size_t e = 0; e < rows.size(); ++e) {  // weight 1 was counted for every entry
        const double r = residual(rows[e], cols[e]);
        sum -= (1.0 - weight[e]) * r * r;
        total -= 1.0 - weight[e];
    }
    run.weighted_error = sum / total;
    return run;
}

}  // namespace

TEST(Pca, WarmStartedPassesReachTheColdPassesError) {
    // Pixel space (P < D) and direction space (P > D).
    for (auto [p, d] : {std::pair{500, 900}, std::pair{900, 500}}) {
        const EmRun cold = weightedEm(p, d, 12, 4, false), warm = weightedEm(p, d, 12, 4, true);
        EXPECT_EQ(cold.later_method, "matrix-free");
        EXPECT_EQ(warm.later_method, "warm-start");
        // Measured 6e-8 and 6e-9 relative apart; float rounding of W and E alone moves the
        // error by about 1e-7. 5e-6 leaves 50 times that, and fails a refinement cut short:
        // one block step per pass misses by 2e-5 and 3e-5 here. Far below what the passes
        // gain (the first pass's error is 1.012 times the fourth's).
        EXPECT_NEAR(warm.weighted_error, cold.weighted_error, 5e-6 * cold.weighted_error)
            << p << " x " << d;
        // The cost that counts for a memory-bound product: passes over the matrix. Lanczos
        // makes one per vector product (measured 147 here), a warm step one for its whole
        // block (measured 15); per vector the warm start does more products (180 vs 147),
        // but a block product of b vectors costs far less than b single ones.
        EXPECT_LT(2 * warm.later_data_passes, cold.later_data_passes) << p << " x " << d;
    }
    // Passes matter here: one pass leaves a larger weighted error than four.
    const EmRun one = weightedEm(500, 900, 12, 1, false), four = weightedEm(500, 900, 12, 4, true);
    EXPECT_GT(one.weighted_error, 1.01 * four.weighted_error);
}

TEST(Pca, BlockLanczosRestartsAndStillAgreesWithDenseSolver) {
    // A slow spectrum (sigma_8 / sigma_9 = 1 / 0.9): the 32-vector basis of 8 wanted fills and
    // restarts from its Ritz vectors before the residuals pass the default tolerance (1e-9).
    const Eigen::MatrixXf x = spectrumMatrix(800, 1000, 200, 0.9, 5);
    PcaOptions options;
    options.components = 8;
    options.method = PcaMethod::BlockLanczos;
    const PcaResult block = truncatedPca(x, options);
    options.method = PcaMethod::Dense;
    const PcaResult dense = truncatedPca(x, options);
    ASSERT_EQ(block.method, PcaMethod::BlockLanczos);
    EXPECT_GT(block.matrix_products, 32);  // it restarted
    ASSERT_EQ(block.components(), 8);
    // The residual test bounds the angle by about 1e-9 / the relative gap (0.19), below the
    // float rounding of the bases (6e-8 per entry); 1e-5 rad is far below a real miss.
    EXPECT_LT(largestPrincipalAngle(block.eigen, dense.eigen), 1e-5);
    // A Ritz value is off by at most its residual, 1e-9 of itself; 1e-7 of the largest
    // leaves room for the double Gram matrices' rounding and still fails a missed pair.
    for (int j = 0; j < 8; ++j)
        EXPECT_NEAR(block.eigenvalues[j], dense.eigenvalues[j], 1e-7 * dense.eigenvalues[0]);
}

TEST(Pca, WarmStartOfTheSameMatrixKeepsItsSubspace) {
    // A converged start is already the answer: one step finds nothing to add.
    const Eigen::MatrixXf x = spectrumMatrix(600, 800, 40, 0.8, 13);
    PcaOptions options;
    options.components = 6;
    options.method = PcaMethod::MatrixFree;
    const PcaResult cold = truncatedPca(x, options);
    options.warm_start = &cold;
    const PcaResult warm = truncatedPca(x, options);
    ASSERT_EQ(warm.components(), 6);
    EXPECT_EQ(warm.method, PcaMethod::WarmStart);
    EXPECT_LE(warm.warm_steps, 2);
    EXPECT_LT(largestPrincipalAngle(warm.eigen, cold.eigen), 1e-6);  // as for Spectra vs dense
    EXPECT_NEAR(relativeResidual(x, warm), relativeResidual(x, cold), 1e-7);
}

TEST(Pca, WarmStartWithTooFewComponentsStartsCold) {
    const Eigen::MatrixXf x = spectrumMatrix(600, 800, 40, 0.8, 14);
    PcaOptions options;
    options.components = 3;
    options.method = PcaMethod::MatrixFree;
    const PcaResult few = truncatedPca(x, options);
    options.components = 6;
    options.warm_start = &few;
    const PcaResult more = truncatedPca(x, options);
    EXPECT_EQ(more.method, PcaMethod::MatrixFree);
    EXPECT_EQ(more.components(), 6);
}

TEST(Pca, WarmStartDoesNotDependOnThreadCount) {
    const Eigen::MatrixXf x = spectrumMatrix(600, 700, 40, 0.8, 15);
    Eigen::MatrixXf y = x;
    y.topRows(30) *= 1.5f;  // a nearby matrix
    PcaOptions options;
    options.components = 6;
    options.method = PcaMethod::MatrixFree;
    const PcaResult start = truncatedPca(x, options);
    options.warm_start = &start;
    PcaResult one, two;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        one = truncatedPca(y, options);
    }
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
        two = truncatedPca(y, options);
    }
    ASSERT_EQ(one.method, PcaMethod::WarmStart);
    EXPECT_GT(one.warm_steps, 1);         // it did refine
    EXPECT_TRUE(one.eigen == two.eigen);  // bit for bit
    EXPECT_TRUE(one.weights == two.weights);
}

TEST(Pca, WarmStartStepCapIsHonouredAndLosesNoEnergy) {
    // A partial refinement (compress.cpp's EM passes take one step) is still a descent step:
    // its subspace captures at least the start's energy of the new matrix (Ky Fan), and no
    // more than the fully refined one.
    const Eigen::MatrixXf x = spectrumMatrix(500, 700, 40, 0.9, 16);
    Eigen::MatrixXf y = x;
    y.topRows(40) *= 1.8f;  // a nearby matrix, its leading subspace turned
    PcaOptions options;
    options.components = 6;
    options.method = PcaMethod::MatrixFree;
    const PcaResult start = truncatedPca(x, options);
    options.warm_start = &start;
    const PcaResult full = truncatedPca(y, options);
    options.warm_max_steps = 1;
    const PcaResult one = truncatedPca(y, options);
    ASSERT_EQ(one.method, PcaMethod::WarmStart);
    ASSERT_GT(full.warm_steps, 1);  // else the cap was not tested
    EXPECT_EQ(one.warm_steps, 1);
    EXPECT_EQ(one.data_passes, 2);  // the start's product and one step
    // Energy of y in the start's pixel-space subspace (orthonormalised weights).
    const Eigen::MatrixXd u =
        Eigen::HouseholderQR<Eigen::MatrixXd>(start.weights.cast<double>()).householderQ() *
        Eigen::MatrixXd::Identity(500, 6);
    const double before = (y.cast<double>().transpose() * u).squaredNorm();
    const auto captured = [&](const PcaResult& r) {
        return r.weights.cast<double>().squaredNorm();
    };
    // Float weights carry 1e-7 relative rounding; the step gains far more than that here.
    EXPECT_GT(captured(one), before * (1.0 + 1e-5));
    EXPECT_LE(captured(one), captured(full) * (1.0 + 1e-6));
}

namespace btf {
namespace {

// choosePcaMethod row by row (pca.h "Solvers"): rows x cols, wanted, asked, dense_limit 512,
// warm usable or not.
TEST(PcaMethodChoice, EachRowOfTheDecisionTable) {
    struct Row {
        const char* why;
        long rows, cols;
        int wanted;
        PcaMethod asked;
        bool warm;
        PcaMethod expected;
        bool note;  // a limit forced the choice
    };
    using M = PcaMethod;
    const Row rows[] = {
        {"auto, small: dense", 256, 6561, 16, M::Auto, false, M::Dense, false},
        {"auto, large: block Lanczos", 4096, 6561, 16, M::Auto, false, M::BlockLanczos, false},
        {"auto, large but n over half: dense", 600, 6561, 300, M::Auto, false, M::Dense, false},
        {"auto, large, warm: warm start", 4096, 6561, 16, M::Auto, true, M::WarmStart, false},
        // 256 >= 8 blocks of max(16, min(16 + 8, 128)) = 24: the Gram matrix costs more
        {"auto, small, warm, cheap block: warm start", 256, 6561, 16, M::Auto, true, M::WarmStart,
         false},
        // 64 < 8 x 24: forming the Gram matrix is cheaper than the warm steps
        {"auto, small, warm, dear block: dense", 64, 6561, 16, M::Auto, true, M::Dense, false},
        {"warm start asked without one: auto", 4096, 6561, 16, M::WarmStart, false, M::BlockLanczos,
         false},
        {"warm start asked, small, without one: auto", 256, 6561, 16, M::WarmStart, false, M::Dense,
         false},
        {"matrix-free with a warm start: warm start", 256, 6561, 16, M::MatrixFree, true,
         M::WarmStart, false},
        {"matrix-free asked", 256, 6561, 16, M::MatrixFree, false, M::MatrixFree, false},
        {"gram-spectra asked, warm ignored", 4096, 6561, 16, M::GramSpectra, true, M::GramSpectra,
         false},
        {"dense asked, warm ignored", 4096, 6561, 16, M::Dense, true, M::Dense, false},
        {"direction space is the small side too", 6561, 600, 16, M::Auto, false, M::MatrixFree,
         false},
        {"as many components as dimensions: dense", 40, 6561, 40, M::MatrixFree, false, M::Dense,
         true},
        {"the same for gram-spectra", 40, 6561, 40, M::GramSpectra, false, M::Dense, true},
        {"dense asked needs no note", 40, 6561, 40, M::Dense, false, M::Dense, false},
    };
    for (const Row& r : rows) {
        const PcaChoice c = choosePcaMethod(r.rows, r.cols, r.wanted, r.asked, 512, r.warm);
        EXPECT_EQ(c.method, r.expected) << r.why << ": got " << pcaMethodName(c.method);
        EXPECT_EQ(!c.note.empty(), r.note) << r.why << ": note '" << c.note << "'";
    }
}

}  // namespace
}  // namespace btf
