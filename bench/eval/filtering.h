// Filtering correctness ("the point of the method"; thesis 5.1, figs. 5.1 and 5.2):
// a surface rendered small, at lod 1..4 (N = R / 2^lod pixels across), by
//   (a) the Embree tracer with many samples per pixel, box-filtered to N: the ground truth;
//   (b) the BTF renderer at that lod (the prefiltered pyramid, thesis 4.1);
//   (c) the relief renderer with mipmapped Ta / Td / Ts (TextureFilter::Mipmap);
//   (d) the relief renderer without (TextureFilter::None);
// and each one's error against (a).
//
// What (a) is, so that the comparison is fair:
//  - Framing and footprint: all four render the synthesizer's rectified image for the view
//    (thesis eq. 3.9; runtime/camera.h rectifiedCamera, synth/trace.h renderImage), so pixel
//    (col, row) of the N-image covers the same square of image coordinates in all four, and
//    that square is exactly one texel of pyramid level lod (level k of an R-image has
//    R / 2^k texels across the same square).
//  - Value: a texel of level k of the BTF's Gaussian pyramid is the coverage-weighted box
//    filter of the traced R-image (synth/pyramid.h), i.e. the mean radiance over the samples
//    in the pixel that hit the surface. (a) is the same quantity with far more samples: the
//    tracer renders the rectified image at truth_scale x R pixels, truth_spp stratified
//    samples each, and each (truth_scale R / N)^2 block is box-filtered by coverage:
//    radiance = sum(L c) / sum(c), coverage = mean(c). So (a) is what the BTF level would
//    hold with no compression, no direction interpolation and no sampling noise; (b)'s error
//    is the method's own, and (c)'s and (d)'s is what one ray per pixel misses.
//  - Light and scene are the synthesizer's: shadows as the scene says, its E0, and its
//    interreflection bounces in (a) (the BTF has them too, the relief renderer none; the
//    JSON records the bounces).
//  - Coverage: the GL renderers decide it per pixel by the centre ray (0 or 1), the truth
//    has fractions at silhouettes. The target's error is taken over the pixels (a) covers
//    completely ("interior": every truth sample hit), where the filtered value is well
//    defined; a method that leaves such a pixel empty is charged its whole radiance there.
//    Partly covered border pixels enter a second figure, the MSE of radiance premultiplied
//    by coverage (each method's 0/1, the truth's fraction) over every pixel either side
//    covers: what a composite over black would show.
//  - Error = RGB MSE: the mean over those pixels and the 3 channels of squared linear
//    radiance differences; a figure per (pair, lod, method), and per (lod, method) the mean
//    over the pairs.
// (b)'s error is split further (FilteringCell): the uncompressed pyramid level (sampling
// alone) and the package's CPU reconstruction (sampling + compression, no direction blend).
#pragma once

#include "check/check.h"
#include "core/image.h"
#include "core/package.h"
#include "core/scene.h"
#include "runtime/render_settings.h"

#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace btf {

// The filtering target: at every lod >= kTargetMinLod, (b)'s error is at most this fraction of
// (c)'s (mean interior MSE over the pairs).
inline constexpr int kTargetMinLod = 2;
inline constexpr double kTargetBtfToMipmapRatio = 1.0 / 3.0;
// A truth pixel counts as "interior" when its coverage is at least this (all samples hit;
// coverage is a mean of 0/1 samples, so anything below is a miss).
inline constexpr float kInteriorCoverage = 0.9999f;

// The methods compared against the truth, in column order.
enum class FilterMethod { Btf, ReliefMipmap, ReliefNone };
inline constexpr int kFilterMethodCount = 3;
const char* filterMethodName(FilterMethod m);  // "btf", "relief-mipmap", "relief-none"

// The default pairs (degrees): views at nadir and off it (17 to 51 degrees), lights oblique
// and low (to 85 degrees); five of them directions of the set (so that (b)'s error is its
// filtering, not its direction blend) and two between them (the blend too).
std::vector<ViewLightPair> filteringPairs();

struct FilteringOptions {
    std::vector<int> lods{1, 2, 3, 4};  // each in [0, package levels), N = R >> lod >= 1
    std::vector<ViewLightPair> pairs;   // empty: filteringPairs()
    int truth_scale = 4;                // (a) is traced at truth_scale x R pixels ...
    int truth_spp = 16;                 // ... with this many stratified samples each
    Interpolation interpolation = Interpolation::Full;  // (b)'s direction interpolation
    RenderSettings gl;                                  // step counts for (b), (c), (d)
    std::filesystem::path output_dir;  // filtering.json + one PNG per pair; empty: none
    int panel_size = 128;              // PNG panel side in pixels (nearest upscaling)
    bool progress = true;              // core/log.h Progress on stderr
    // Recorded in filtering.json only.
    std::string scene_file, package_file;
    std::vector<std::string> overrides;
};

// Error of one method's N x N image against the truth's.
struct FilterError {
    double mse = 0;                // interior pixels (the target's figure)
    double mse_premultiplied = 0;  // every pixel either covers, radiance x coverage
    int interior_pixels = 0;       // pixels the truth covers completely
    int interior_missed = 0;       // of those, pixels the method left empty
    int covered_pixels = 0;        // pixels either side covers (the second figure's count)
};

struct FilteringCell {
    int lod = 0, size = 0;  // N = size
    std::array<FilterError, kFilterMethodCount> error;
    std::array<double, kFilterMethodCount> seconds{};  // GL render + read back
    // Where (b)'s error comes from (interior MSE against the truth, like FilterError::mse):
    //  - pyramid_mse: the uncompressed pyramid level, i.e. the synthesizer's own R-image of
    //    the exact pair (btf.spp samples per pixel) box-filtered by coverage to N: sampling
    //    noise alone;
    //  - package_mse: the package's CPU reconstruction (core/package.h reconstructImage) of
    //    levels lod .. L-1 for the pair, when both directions are in the set (< 0 otherwise):
    //    sampling + compression, no direction interpolation.
    double pyramid_mse = 0;
    double package_mse = -1;
};

struct FilteringPairResult {
    ViewLightPair pair;
    std::vector<FilteringCell> cells;  // one per options.lods entry, in order
    double truth_seconds = 0;
    std::string image;  // PNG file name in output_dir, or empty
};

// Per lod over all pairs.
struct FilteringSummary {
    int lod = 0, size = 0;
    std::array<double, kFilterMethodCount> mean_mse{};                // interior
    std::array<double, kFilterMethodCount> mean_mse_premultiplied{};  // with borders
    double mean_pyramid_mse = 0;     // FilteringCell::pyramid_mse over all pairs
    double mean_package_mse = 0;     // package_mse over the pairs of the set ...
    double mean_btf_mse_in_set = 0;  // ... and (b)'s mse over the same pairs
    int pairs_in_set = 0;
    double btf_to_mipmap = 0;  // mean_mse[Btf] / mean_mse[ReliefMipmap] (0 if that is 0)
};

struct FilteringResult {
    std::vector<FilteringPairResult> pairs;
    std::vector<FilteringSummary> lods;
    // Every lod >= kTargetMinLod run has btf_to_mipmap <= kTargetBtfToMipmapRatio; false
    // when no such lod was run.
    bool target_met = false;
    nlohmann::json json;  // what filtering.json holds
};

// Coverage-weighted box filter of an RGBA image (A = coverage) by an integer factor:
// radiance = sum(L c) / sum(c) over each factor x factor block (0 where nothing is covered),
// coverage = mean(c); the pyramid's own filter (synth/pyramid.h). Throws Error unless the
// image is RGBA and its sides are multiples of factor.
Image boxFilterByCoverage(const Image& image, int factor);

// Error of `method` (RGBA, A = 0/1) against `truth` (RGBA, A in [0, 1]), same size.
FilterError filterError(const Image& method, const Image& truth);

// Renders and compares every pair at every lod. `package` must be the scene's (same
// resolution R, depth, tiling; Error otherwise). With options.output_dir set, creates it and
// writes one PNG per pair (rows: the lods; columns: truth | BTF | relief mipmapped | relief
// unfiltered; empty pixels dark magenta, partly covered ones blended toward it) and
// filtering.json last, each atomically. Throws Error on a bad option, no EGL / GL 4.5, or a
// failed write.
FilteringResult runFiltering(const Scene& scene, const Package& package,
                             const FilteringOptions& options);

}  // namespace btf
