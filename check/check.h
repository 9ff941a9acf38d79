// btf-check as a library: the same view/light pairs rendered by the GL relief renderer
// (runtime/, relaxed cone stepping, thesis 3.1.2) and by the Embree tracer (synth/trace.h,
// the synthesizer's BTF images), both in the synthesizer's rectified framing (thesis eq.
// 3.9), compared pixel for pixel.
//
// Both sides render direct light only: interreflection is forced off (the GL renderer has
// none), shadows follow the scene (btf-check's command line turns them on unless --set says
// otherwise). Sampling: both take the same points. With spp = k x k, each renders a (k R)^2
// image with one ray through each pixel centre (the tracer at btf.spp 1, the GL renderer's
// one fragment per pixel), and each k x k block becomes one pixel as the tracer averages its
// samples: radiance = the mean over the samples that hit, coverage = the fraction that hit
// (synth/trace.h). The tracer's own btf.spp > 1 jitters samples inside strata, which would
// compare different points (Monte Carlo noise, not disagreement), so it is not used.
//
// Curved bases (scene "base" torus or sphere): a pair's view (theta, phi) is the
// direction of an orbit camera around the object's centre (world z up; the framing of
// btf-view, runtime/headless.h makeCamera: the displaced surface's bounding sphere spans 80%
// of the image height), its light a world-space direction. The GL side is the curved relief
// renderer (bent rays in tangent space, thesis algorithm 5), the Embree side the displaced
// base mesh (synth/curved_trace.h), both through the same perspective camera and the same
// k x k pixel-centre samples, so the metrics measure the bent rays' silhouette and shading
// error. Shadows count the relief volume only unless CheckOptions::shadow_reach says Object
// (the renderer does not trace object-scale shadows). No view is "grazing" there: every
// image holds its silhouette, so both summaries cover all pairs.
#pragma once

#include "core/directions.h"
#include "core/image.h"
#include "core/scene.h"
#include "runtime/render_settings.h"
#include "synth/curved_trace.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace btf {

// The agreement targets (README, btf-check) over the pairs away from grazing views.
inline constexpr double kTargetMedianPsnr = 40.0;          // dB, peak 1
inline constexpr double kTargetCoverageAgreement = 0.995;  // per pair (min over pairs)
// Views at or beyond this zenith angle (degrees) are "grazing": the 85-degree ring.
inline constexpr float kGrazingViewTheta = 80.0f;

// One view/light pair, degrees. View theta in [0, 90), light theta in [0, 90]; phi any
// finite value (wrapped into [0, 360)).
struct ViewLightPair {
    float view_theta = 0, view_phi = 0, light_theta = 0, light_phi = 0;
    std::string text() const;       // "VT,VP:LT,LP"
    bool inHemisphere() const;      // the ranges above (phi finite)
    ViewLightPair wrapped() const;  // both phi wrapped into [0, 360)
    Direction view() const;         // radians
    Direction light() const;
    // "PREFIX_NN_vVT_VP_lLT_LP.png", the file name of pair number `index`'s picture.
    std::string imageName(const char* prefix, size_t index) const;
    nlohmann::json toJson() const;  // {"view": {theta, phi}, "light": {theta, phi}}
};

// "VT,VP:LT,LP;VT,VP:LT,LP;..." (degrees; a trailing ';' is allowed). Throws Error naming the
// offending item.
std::vector<ViewLightPair> parsePairs(const std::string& text);

// The default spread: 18 pairs, three per view ring (theta_v = 0, 17, 34, 51, 68, 85) at
// different azimuths, lights on every ring (85 degrees on six of them), in front of, beside
// and behind the view. Views are directions of the 81; 14 of the 18 lights are too.
std::vector<ViewLightPair> defaultPairs();

// The default spread for curved bases: 8 orbit views from overhead to nearly edge-on at
// different azimuths, lights in front of, beside and behind the object (world directions).
std::vector<ViewLightPair> defaultCurvedPairs();

// Image side btf-check uses on a curved base when CheckOptions::size is 0 (a perspective view
// of the whole object; the scene's btf.resolution is a BTF image's side, too small here).
inline constexpr int kCurvedCheckSize = 128;

struct CheckOptions {
    int size = 0;       // image side in pixels; 0 = the scene's btf.resolution (curved: 128)
    int spp = 1;        // samples per pixel, both sides: a square k x k
    RenderSettings gl;  // step counts (mode, light, shadows are set per pair)
    std::filesystem::path output_dir;    // where check.json and PNGs go; empty = write nothing
    bool progress = true;                // core/log.h Progress on stderr
    std::vector<std::string> overrides;  // the --set list, recorded in check.json only
    std::string scene_file;              // recorded in check.json only
    // Curved bases: which geometry may shadow in the Embree image (synth/curved_trace.h).
    ShadowReach shadow_reach = ShadowReach::Volume;
    // Light every pair by the scene's light.environment instead of its light direction: GL
    // relief with the sky on the 81 directions against Embree's discretized image (the same
    // discretization, synth/env_trace.h), and that against Embree's converged image (what
    // the 81 directions cost). Flat bases only.
    bool environment = false;
};

// Pixel statistics of one pair. RGB differences are taken over pixels both renderers cover
// (coverage > 0.5); MSE is the mean over those pixels and the 3 channels.
struct PairMetrics {
    int pixels = 0;
    int both_covered = 0;
    int gl_covered = 0;
    int embree_covered = 0;
    int coverage_agree = 0;  // both covered or both empty
    double mse = 0;
    double max_error = 0;  // largest |GL - Embree| over RGB
    double psnr() const;   // 10 log10(1 / MSE) dB: peak 1; MSE floored at 1e-20 (200 dB)
    double coverageAgreement() const;  // coverage_agree / pixels (1 for no pixels)
};

struct PairResult {
    ViewLightPair pair;
    bool grazing = false;  // view theta >= kGrazingViewTheta (flat bases only)
    PairMetrics metrics;
    double gl_seconds = 0, embree_seconds = 0;
    std::string image;  // the PNG written for it (file name in output_dir), or empty
    // CheckOptions::environment: Embree discretized against Embree converged, the converged
    // image's own noise (MSE of two seeds / 2: what of the MSE is Monte Carlo noise) and time.
    std::optional<PairMetrics> discretization;
    double converged_noise_mse = 0, converged_seconds = 0;
};

// Over a set of pairs: median PSNR (mean of the middle two for an even count), the worst
// PSNR, coverage agreement and max error; `meets_target` against the constants above.
struct CheckSummary {
    int pairs = 0;
    double median_psnr = 0, min_psnr = 0, min_coverage_agreement = 1, max_error = 0;
    bool meets_target = true;  // vacuously true for no pairs
};

struct CheckResult {
    std::vector<PairResult> pairs;
    CheckSummary away_from_grazing;  // view theta < kGrazingViewTheta
    CheckSummary all;
    int size = 0, spp = 1;
    nlohmann::json json;  // what check.json holds
};

// Renders every pair both ways and compares them; with options.output_dir set, creates the
// folder and writes one PNG per pair (GL | Embree | false-colour difference) and check.json
// last, each atomically. Throws Error on a bad option or pair, no EGL / GL 4.5, or a failed
// write (files already committed stay).
CheckResult runCheck(const Scene& scene, const std::vector<ViewLightPair>& pairs,
                     const CheckOptions& options);

// The scene's record in check.json and filtering.json: file, name, the --set overrides,
// height map size, depth, tiled, shadows. Callers add what their comparison depends on.
nlohmann::json sceneJson(const Scene& scene, const std::string& file,
                         const std::vector<std::string>& overrides);

// Creates the output folder `dir` (and its parents); Error naming it if that fails.
void createOutputFolder(const std::filesystem::path& dir);

}  // namespace btf
