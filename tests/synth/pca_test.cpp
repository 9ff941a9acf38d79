// Truncated PCA (synth/pca.h): exactness on low-rank data, rank deficiency, agreement of
// Spectra with a dense solver, determinism.
#include "synth/pca.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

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
    // Auto takes the matrix-free Spectra path at this size.
    const Eigen::MatrixXf x = spectrumMatrix(700, 900, 5, 0.5, 1);
    for (PcaMethod method :
         {PcaMethod::Auto, PcaMethod::MatrixFree, PcaMethod::GramSpectra, PcaMethod::Dense}) {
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
    for (PcaMethod method : {PcaMethod::Auto, PcaMethod::MatrixFree, PcaMethod::Dense}) {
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
    for (PcaMethod method : {PcaMethod::MatrixFree, PcaMethod::GramSpectra}) {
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
