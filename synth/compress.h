// btf-synth stage 2, filter + compress (thesis 3.3, 3.4; Ma et al. 2005): the raw BTF becomes
// per pyramid level and Y/Cb/Cr channel a truncated PCA (eigen-ABRDFs + per-pixel weights),
// plus the mean ABRDF of the Gaussian level (direct, and the Blinn-Phong fit with
// btf.mean = fit).
//
// Steps: RGB -> YCbCr per image (core/ycbcr.h); mask-aware filter pyramid per image with the
// border mode (synth/pyramid.h); per level k and channel c the P_k x 6561 matrix
// (synth/level_matrix.h) -> truncatedPca (synth/pca.h) with btf.components[c] components;
// the Gaussian level is centred on its mean ABRDF mu (coverage-weighted mean over the
// level's covered pixels; with border none over all pixels) before its PCA; impute-N runs N
// PCA passes, re-estimating the empty entries from the previous pass's reconstruction
// (thesis 3.4 "Multiple PCA passes", after Ilin & Raiko 2010).
//
// Coverage weighting: with a masked border mode the PCA minimises the coverage-weighted
// squared error, sum over entries of c (x - W E^T)^2 with c the texel's coverage in its view,
// rather than the plain sum. That is the norm the pyramid itself is built in (G_{k+1} is the
// coverage-weighted mean of G_k: its least-squares fit in this norm) and the one in which a
// texel's error shows: a texel stands for c of its area, so a partly covered texel at a
// silhouette or at the empty border of a non-tiled surface counts for what it covers, not as
// much as an interior one. The plain PCA spends its components on those texels, which carry
// most of a coarse level's error (README "Deviations" and the evaluation report measure
// both). The weighted fit has no closed form; it runs passes of EM for weighted low-rank
// approximation (Srebro and Jaakkola 2003): each pass sets every partly trusted entry to
// c x + (1 - c) W E^T from the previous pass and redoes the PCA; the data go back into the
// matrix before the residual is taken. Empty entries are part of the data with black and
// average (the thesis's modes: the filling is what the PCA sees) and weight 0 with impute,
// whose N passes are this same iteration (impute-N runs N passes). With black and average the
// passes stop once one lowers the objective by less than kCoverageWeightTolerance of it, or
// after kCoverageWeightPasses; the objective costs no pass over the matrix (the PCA's residual
// is its energy less that of the weights, and only the weighted entries' terms differ). A
// level with every texel fully covered in every view (a tiled surface) has nothing to weight:
// one pass. Passes 2..N start from the previous pass's subspace (synth/pca.h,
// PcaMethod::WarmStart) and take kCoverageWeightSteps block Krylov steps of it, not a
// converged solve: the step cannot lose captured energy, so the pass stays a descent step of
// the EM, and the next pass goes on from where it stopped (bench-stage2 --compare runs the
// fully refined passes beside them). Only
// the originals of the weighted entries are kept aside, not a second matrix (with the
// average border at 1 spp level 0 has none and runs one pass; with impute the empty
// entries are kept too).
//
// Closed loop: levels are compressed coarse to fine, and each level's PCA residual (its
// matrix minus W E^T, nearest-upsampled) is added to the next finer level's matrix on the
// covered entries before that level is compressed. Level k then encodes G_k - up(G'_{k+1}),
// G' the reconstruction from the compressed coarser levels, rather than the open-loop
// G_k - up(G_{k+1}) of thesis 3.3.1, and the package reconstructs every Gaussian level up to
// that level's own residual, where open loop the residuals of all coarser levels add up at
// every lod (bench-gl_filtering measures both against box-filtered Embree). The package
// layout and the renderers are unchanged: reconstruction is the same sum.
//
// Memory: the level matrices are built and compressed one channel at a time (R^2 x n^2
// floats for level 0, a third of that for all the others together), coarse to fine, each
// freed once its residual has gone into the next finer level. Levels 1..L-1 are built first
// and level 0 only when they are done, so that the level-0 matrix never shares the memory
// with the coarser levels' matrices and PCA workspaces, at the price of filtering every
// image twice. compressBtf keeps the raw BTF whole (the error pass reads it last), so its
// peak holds the raw BTF beside level 0's and level 1's matrices (level 1's residual goes
// into level 0). compressConsumingRaw builds each channel's level-0 matrix in the raw BTF's
// own memory, which gives back as much as the matrix takes, so its peak is the raw BTF
// beside one channel's coarser levels (README, "Peak memory"). The channels are not run
// concurrently: three level-0 matrices at once would be a second raw BTF.
#pragma once

#include "core/package.h"
#include "core/scene.h"
#include "synth/pca.h"
#include "synth/raw_btf.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace btf {

// The coverage-weighted fit with border black or average (see above). A cap on its passes:
// the first passes gain most (traced stones, R 64, Y, fully covered texels of level 2: 1 pass
// 7.62e-4, 2 passes 7.03e-4, 4 passes 6.61e-4, 8 passes 6.26e-4).
inline constexpr int kCoverageWeightPasses = 4;
// The gain, relative to the objective, below which the passes stop: a tenth of the spread of
// the luminance weighted errors between two Monte Carlo seeds of one scene; ten times more
// let the chroma image errors rise above the fixed passes' (bench-stage2 --compare).
inline constexpr double kCoverageWeightTolerance = 1e-3;
// Block Krylov steps per warm pass: one gives the package errors of fully refined passes
// (within the seed-to-seed spread) at a fraction of the products.
inline constexpr int kCoverageWeightSteps = 1;
// The tolerance of a level's cold (first) solve (Spectra's test, which the block Lanczos
// solver shares), where PcaOptions' default is 1e-9. Against 1e-9, at each scene's own
// settings and at stones' border none / black and 1 spp, 1e-4 moved the package's RGB, Y, Cb
// and Cr MSE by at most 8e-8 of themselves while the PCA took 4-22% less time. 1e-2 against
// 1e-4, every scene at its own settings: 9-26% fewer products (stones 728 -> 640), the MSE
// moved by at most 1.4e-4 of themselves (islands' Y), each channel 5-10^4 times less than
// between Monte Carlo seeds 0 and 1 of the same scene (stones: RGB 0.72%, Y 0.73%, Cb
// 1.8e-5, Cr 1.5e-4 between seeds; 4.0e-6, 4.3e-6, 3.8e-6, 8.5e-7 by the tolerance).
// 1e-1 moved stones' RGB MSE by 0.23%.
inline constexpr double kLevelPcaTolerance = 1e-2;

// How the coverage-weighted passes run (see "Coverage weighting"): the defaults are the
// stage's; bench-stage2 --compare runs other choices beside them on the same raw BTF.
struct CoverageFit {
    int max_passes = kCoverageWeightPasses;       // with border black / average
    int warm_steps = kCoverageWeightSteps;        // block Krylov steps per warm pass, cap
    double warm_tolerance = kWarmStartTolerance;  // ends a pass's steps before the cap
    // Stop when a pass lowers the objective by less than this, relative; negative: never.
    double tolerance = kCoverageWeightTolerance;
};

struct ChannelBasis {
    Eigen::MatrixXf eigen;    // 6561 x k: column j = eigen-ABRDF j, row = view * 81 + light
    Eigen::MatrixXf weights;  // P_k x k: row = pixel y * s_k + x (row 0 = top image row)
    int components() const { return int(eigen.cols()); }
};

struct CompressedBtf {
    int resolution = 0;
    std::vector<int> level_sizes;  // pyramidLevelSizes(resolution)
    std::array<int, 3> requested_components{0, 0, 0};
    BorderMode border = BorderMode::Average;
    int impute_passes = 0;
    MeanMode mean_mode = MeanMode::Direct;
    DirectionSet directions;  // the raw BTF's set: n views x n lights, n = directions.count()
    std::vector<std::array<ChannelBasis, 3>> levels;  // [k][c]
    std::vector<float> mean;                          // 6561 x 3: mean[(view * 81 + light) * 3 + c]
    std::optional<MeanFit> mean_fit;                  // with mean_mode Fit

    int levelCount() const { return int(level_sizes.size()); }
    // Components per channel that the package reserves: the most any level kept.
    std::array<int, 3> componentSlots() const;
};

struct LevelChannelStats {
    int level = 0;
    int channel = 0;
    int requested = 0;
    int kept = 0;
    double energy = 0.0;        // sum of squares of the (centred) level matrix
    double captured = 0.0;      // fraction of that energy in the kept components
    double mse = 0.0;           // over covered entries of the level, after the last pass: with
                                // the closed loop, the error of Gaussian level k as reconstructed
    double weighted_mse = 0.0;  // the same weighted by coverage (the fit's objective)
    double seconds = 0.0;
    std::string method;
    long products = 0;
    int passes = 1;
    std::string note;
};

struct CompressStats {
    std::vector<LevelChannelStats> levels;  // level-major, then Y, Cb, Cr
    // Full reconstruction (all levels + mean) against the raw images over covered pixels:
    std::array<double, 3> image_mse{0, 0, 0};          // per Y, Cb, Cr (thesis table 5.4)
    std::array<double, 3> image_mean_square{0, 0, 0};  // of the raw Y, Cb, Cr: the scale
    double rgb_mse = 0.0;                              // RGB, mean over channels (fig. 5.3)
    // The same with the fitted mean in place of the direct one (mean mode fit only).
    std::optional<std::array<double, 3>> image_mse_fitted;
    std::optional<double> rgb_mse_fitted;
    std::optional<std::array<double, 3>> fit_mse;  // fit against the direct mean, per channel
    std::string fit_status;
    int fit_evaluations = 0;
    double covered_fraction = 0.0;  // of all level-0 pixels over all views
    double seconds_filter = 0.0;    // building the level matrices
    double seconds_pca = 0.0;
    double seconds_fit = 0.0;
    double seconds_error = 0.0;  // the reconstruction-error pass
    double seconds_total = 0.0;

    nlohmann::json toJson() const;
};

// Runs the stage. Settings used: components, border, impute_passes, mean (resolution comes
// from the raw BTF). With stats, also measures the reconstruction errors (one more pass over
// the raw BTF). Throws Error for an inconsistent raw BTF (sizes, a non-finite value, a mask
// outside [0, 1]). The settings must lie within core/limits.h (the scene reader checks them).
CompressedBtf compressBtf(const RawBtf& raw, const BtfSettings& settings,
                          CompressStats* stats = nullptr, const CoverageFit& coverage_fit = {});

// compressBtf where the raw BTF is not needed afterwards: its RGB is taken over (raw.rgb is
// left empty; mask, resolution and directions stay) so that each channel's level-0 matrix is
// built in its memory (synth/level_matrix.h, ConsumedRaw), and the result is compressBtf's
// bit for bit. Stats get everything but the reconstruction errors, which need the raw BTF
// (image_mse, rgb_mse and covered_fraction stay 0).
CompressedBtf compressConsumingRaw(RawBtf& raw, const BtfSettings& settings,
                                   CompressStats* stats = nullptr,
                                   const CoverageFit& coverage_fit = {});

// The compressed BTF's reconstruction of image (view, light) at level 0 in YCbCr, levels
// finest_level .. L-1: out[(y * R + x) * 3 + c]. With fitted_mean the fit replaces mu.
void reconstructYCbCr(const CompressedBtf& btf, int view, int light, float* out,
                      int finest_level = 0, bool fitted_mean = false);

}  // namespace btf
