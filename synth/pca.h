// Truncated PCA of one pyramid level and channel (thesis 3.3.2, eq. 3.10-3.11; Ma et al.
// 2005): the P x D data matrix X (one row per pixel, the pixel's ABRDF of D = 81 x 81 values)
// is approximated by W E^T with n orthonormal eigen-ABRDFs E (D x n, the leading eigenvectors
// of X^T X) and per-pixel weights W = X E (P x n, eq. 3.10: scalar products with the
// eigen-ABRDFs). The caller centres X when it wants a centred PCA (the Gaussian level).
//
// Solvers (PcaMethod):
//   MatrixFree  Spectra's Lanczos (SymEigsSolver) on the operator x -> X (X^T x) (or
//               X^T (X x) when P > D), applied straight from X in one pass over the matrix
//               per product, in double precision, in parallel;
//   GramSpectra the same Lanczos on the explicitly formed Gram matrix (min(P, D)^2);
//   Dense       the Gram matrix and Eigen's dense SelfAdjointEigenSolver (every eigenpair);
//   Auto        Dense for tiny problems (min(P, D) <= dense_limit, or n above half of
//               min(P, D), where Lanczos would span nearly everything anyway; Spectra needs
//               n < min(P, D)), MatrixFree otherwise. Measured on the traced stones BTF at
//               R = 64, Y, 16 components (bench/pca.cpp; 2 shared cores): level 0 (4096 px)
//               matrix-free 0.9 s, Gram + Spectra 34 s (forming the double Gram matrix is
//               most of it), dense 95 s; level 1 (1024 px) 0.66 s vs dense 5.4 s; level 2
//               (256 px) 0.10 vs 0.18 s; level 3 (64 px) 0.009 vs 0.024 s.
// Rank: components whose eigenvalue is below kPcaRankTolerance times the largest are dropped,
// and data whose mean square is below kPcaVarianceFloor^2 gets none (a grayscale surface's
// Cb/Cr), so asking for more components than the rank returns the rank, never a solver
// failure. Results do not depend on the thread count (fixed work split, ordered sums).
#pragma once

#include <Eigen/Core>

#include <string>

namespace btf {

enum class PcaMethod { Auto, MatrixFree, GramSpectra, Dense };
const char* pcaMethodName(PcaMethod method);

// Relative eigenvalue below which a component is numerical noise. The products are exact to
// about 1e-15 relative (double sums of float data); a component this small holds 1e-10 of
// the energy, far below anything that shows in the reconstruction error.
inline constexpr double kPcaRankTolerance = 1e-10;
// Root mean square below which data counts as "no variance": 1e-7 of radiance E0 = 1 is
// 10^4 times below an 8-bit display step and far above float noise of exact zeros (0).
inline constexpr double kPcaVarianceFloor = 1e-7;

struct PcaOptions {
    int components = 0;  // n asked for (>= 0)
    PcaMethod method = PcaMethod::Auto;
    double tolerance = 1e-9;  // Spectra's relative eigenvalue tolerance
    int dense_limit = 512;    // Auto: Dense when min(P, D) <= this
};

struct PcaResult {
    Eigen::MatrixXf eigen;               // D x k, orthonormal columns, k <= n
    Eigen::MatrixXf weights;             // P x k
    Eigen::VectorXd eigenvalues;         // k eigenvalues of X^T X, descending
    double energy = 0.0;                 // sum of squares of X
    PcaMethod method = PcaMethod::Auto;  // the solver that ran
    long matrix_products = 0;            // operator applications (Spectra) or 0
    double seconds = 0.0;
    std::string note;  // what fell back, if anything did

    int components() const { return int(eigen.cols()); }
};

// X is column-major: column j (one image: the level's pixels) is contiguous. Precondition:
// X is finite.
PcaResult truncatedPca(const Eigen::Ref<const Eigen::MatrixXf>& data, const PcaOptions& options);

// The Gram matrix of the smaller side: X X^T when P <= D, else X^T X (double, symmetric,
// both triangles filled), formed block-wise in parallel with double products.
Eigen::MatrixXd gramMatrix(const Eigen::Ref<const Eigen::MatrixXf>& data);

}  // namespace btf
