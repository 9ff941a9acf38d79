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
//   BlockLanczos  block Lanczos on X X^T (P <= D only): the Krylov basis grows by blocks of
//               kLanczosBlock vectors, each block's product one pass over X through the
//               block kernel (synth/block_product.h), Rayleigh-Ritz on the whole basis,
//               thick restart from the leading Ritz vectors when it is full, and Spectra's
//               stopping test (every wanted Ritz pair's residual within `tolerance` of its
//               value). Reading X, not arithmetic, bounds a product, so a block of 4 costs
//               about what Lanczos pays for one or two vectors and needs a third of the
//               passes (bench-pca: stones' level 0, Y: 16 passes against 47, 1.55x faster);
//   GramSpectra the same Lanczos on the explicitly formed Gram matrix (min(P, D)^2);
//   Dense       the Gram matrix and Eigen's dense SelfAdjointEigenSolver (every eigenpair);
//   Auto        Dense for tiny problems (min(P, D) <= dense_limit, or n above half of
//               min(P, D), where Lanczos would span nearly everything anyway; Spectra needs
//               n < min(P, D)), BlockLanczos otherwise where P <= D and MatrixFree where
//               P > D, or WarmStart where a previous result is given (choosePcaMethod).
//               Forming the double Gram matrix costs more than the whole matrix-free solve
//               on every level but the smallest (bench-pca times them side by side);
//   WarmStart   refinement of a previous result on a nearby matrix (below); asked for
//               without one, it is Auto.
//
// Warm start (PcaOptions::warm_start): an iterative fit that redoes the PCA of a matrix that
// changed a little (the coverage-weighted passes of compress.cpp change a few percent of the
// entries per pass) starts from the previous subspace instead of a cold solve. Block Krylov
// iteration of depth 2 with Rayleigh-Ritz: with Q the current vectors on the small side (A =
// X X^T or X^T X; the n wanted and kWarmStartOversampling n more, which carry the directions
// that compete with the n-th, so the wanted ones converge at a rate set by the (b+1)-th
// eigenvalue, not the (n+1)-th), each step orthonormalises the residual Y = (I - Q Q^T) A Q and
// keeps the leading Ritz pairs of A on span[Q, Y]. A step is one pass over X for the whole
// block (double GEMMs on chunks of X converted to double, each chunk used for both X^T v and
// X (X^T v) while it is in cache), where Lanczos makes one pass per vector and the dense
// solver forms the whole Gram matrix. The captured energy never falls (the span holds the
// previous Q; Ky Fan), so an EM pass stays a descent step however early it stops. It stops
// when a step turns the wanted subspace by less than kWarmStartTolerance (the next pass's
// fill values move with the subspace, to first order: an energy test would stop far too
// early, energy being second order in the angle), or after PcaOptions::warm_max_steps
// (kWarmStartMaxSteps unless told; compress.cpp's EM passes take fewer). Auto takes
// it over the matrix-free solver, and over the dense one where the Gram matrix costs more
// than kWarmStartDenseRatio blocks (min(P, D) >= that many block widths). Without a usable
// previous result (other shape, fewer components than asked for, no room for span[Q, Y]) the
// cold solver runs.
// The warm and cold solves reach the same coverage-weighted errors (bench-stage2 runs both
// side by side); the warm one is faster overall, though not on a level where Lanczos needs
// few products per pass.
//
// Rank: components whose eigenvalue is below kPcaRankTolerance times the largest are dropped,
// and data whose mean square is below kPcaVarianceFloor^2 gets none (a grayscale surface's
// Cb/Cr), so asking for more components than the rank returns the rank, never a solver
// failure. Results do not depend on the thread count (fixed work split, ordered sums).
#pragma once

#include <Eigen/Core>

#include <string>

namespace btf {

enum class PcaMethod { Auto, MatrixFree, GramSpectra, Dense, WarmStart, BlockLanczos };
const char* pcaMethodName(PcaMethod method);

// Relative eigenvalue below which a component is numerical noise. The products are exact to
// about 1e-15 relative (double sums of float data); a component this small holds 1e-10 of
// the energy, far below anything that shows in the reconstruction error.
inline constexpr double kPcaRankTolerance = 1e-10;
// Root mean square below which data counts as "no variance": 1e-7 of radiance E0 = 1 is
// 10^4 times below an 8-bit display step and far above float noise of exact zeros (0).
inline constexpr double kPcaVarianceFloor = 1e-7;

// Warm start (see above): extra vectors per wanted one; the sine of the turn of the wanted
// subspace that ends the refinement (traced stones, cold vs warm coverage-weighted error:
// 1e-3 rad and 3e-3 rad both agree to 1e-6 relative, 3e-3 saving a fifth of the products;
// a test on the energy, a step gaining under 1e-5 of what is still missed, without
// oversampling, missed by 1e-3 at level 2); a step cap; and the Gram-to-block cost ratio
// above which the warm start replaces the dense solver (a warm pass took about 4 steps of
// one block each there, and forming the Gram matrix costs min(P, D) vectors' worth).
inline constexpr double kWarmStartOversampling = 0.5;
inline constexpr double kWarmStartTolerance = 3e-3;
inline constexpr int kWarmStartMaxSteps = 40;
inline constexpr long kWarmStartDenseRatio = 8;

// Block Lanczos (see "Solvers"): vectors per block (a pass over X for 4 vectors costs little
// more than for one: it is bound by reading X), and a cap on its steps.
inline constexpr long kLanczosBlock = 4;
inline constexpr int kLanczosMaxSteps = 500;

struct PcaResult;

struct PcaOptions {
    int components = 0;  // n asked for (>= 0)
    PcaMethod method = PcaMethod::Auto;
    double tolerance = 1e-9;  // Spectra's relative eigenvalue tolerance
    int dense_limit = 512;    // Auto: Dense when min(P, D) <= this
    // A result of the PCA of a nearby matrix of the same shape (see "Warm start"); must stay
    // alive during the call. nullptr: a cold start.
    const PcaResult* warm_start = nullptr;
    // The warm start's stopping rule (see "Warm start"): the turn that ends it and its cap on
    // block Krylov steps (>= 1).
    double warm_tolerance = kWarmStartTolerance;
    int warm_max_steps = kWarmStartMaxSteps;
};

struct PcaResult {
    Eigen::MatrixXf eigen;               // D x k, orthonormal columns, k <= n
    Eigen::MatrixXf weights;             // P x k
    Eigen::VectorXd eigenvalues;         // k eigenvalues of X^T X, descending
    double energy = 0.0;                 // sum of squares of X
    PcaMethod method = PcaMethod::Auto;  // the solver that ran
    long matrix_products = 0;            // operator applications to one vector, or 0
    long data_passes = 0;                // passes over X for them (a warm step does a block)
    int warm_steps = 0;                  // block Krylov steps of a warm start
    double seconds = 0.0;
    std::string note;  // what fell back, if anything did

    int components() const { return int(eigen.cols()); }
};

// The solver truncatedPca runs for a rows x cols matrix and `wanted` components (already at
// most min(rows, cols)) when `asked` is requested; `warm_usable`: a usable warm start is given
// (same shape, enough components, 2 wanted + 1 <= min(rows, cols)). The decision table of
// "Solvers" above, without the dense fallback when Spectra does not converge. note says why
// the choice differs from the ask where a limit forced it, else it is empty.
struct PcaChoice {
    PcaMethod method;
    std::string note;
};
PcaChoice choosePcaMethod(long rows, long cols, int wanted, PcaMethod asked, int dense_limit,
                          bool warm_usable);

// X is column-major: column j (one image: the level's pixels) is contiguous. Precondition:
// X is finite.
PcaResult truncatedPca(const Eigen::Ref<const Eigen::MatrixXf>& data, const PcaOptions& options);

// The Gram matrix of the smaller side: X X^T when P <= D, else X^T X (double, symmetric,
// both triangles filled), formed block-wise in parallel with double products.
Eigen::MatrixXd gramMatrix(const Eigen::Ref<const Eigen::MatrixXf>& data);

}  // namespace btf
