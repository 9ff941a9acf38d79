#include "check/check.h"

#include "check/compare.h"
#include "core/atomic_file.h"
#include "core/base_surface.h"
#include "core/degrees.h"
#include "core/directions.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/log.h"
#include "core/math.h"
#include "core/names.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "synth/curved_trace.h"
#include "synth/env_trace.h"
#include "synth/trace.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <tuple>

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string formatDegrees(float value) {
    char s[32];
    std::snprintf(s, sizeof(s), "%g", double(value));
    return s;
}

// Parses one "THETA,PHI" (degrees) of item `item` (for messages).
void parseDirection(const std::string& part, const std::string& item, const char* what,
                    float max_theta, bool theta_max_inclusive, float* theta, float* phi) {
    const std::string usage = "--pairs: '" + item + "': expected VT,VP:LT,LP in degrees";
    const auto angles = parseDegreePair(part);
    if (!angles) throw Error(usage);
    std::tie(*theta, *phi) = *angles;
    const bool theta_ok =
        *theta >= 0.0f && (theta_max_inclusive ? *theta <= max_theta : *theta < max_theta);
    if (!std::isfinite(*theta) || !std::isfinite(*phi) || !theta_ok)
        throw Error("--pairs: '" + item + "': " + what + " theta must be in [0, " +
                    formatDegrees(max_theta) + (theta_max_inclusive ? "]" : ")") +
                    " degrees and phi finite");
    *phi = wrapDegrees360(*phi);
}

// k for spp = k * k (0 when spp is not a square).
int sampleGridSide(int spp) {
    for (int k = 1; k * k <= spp; ++k)
        if (k * k == spp) return k;
    return 0;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

CheckSummary summarize(const std::vector<PairResult>& results, bool away_from_grazing) {
    CheckSummary s;
    std::vector<double> psnr;
    for (const PairResult& r : results) {
        if (away_from_grazing && r.grazing) continue;
        ++s.pairs;
        psnr.push_back(r.metrics.psnr());
        s.min_coverage_agreement =
            std::min(s.min_coverage_agreement, r.metrics.coverageAgreement());
        s.max_error = std::max(s.max_error, r.metrics.max_error);
    }
    if (!psnr.empty()) {
        s.median_psnr = median(psnr);
        s.min_psnr = *std::min_element(psnr.begin(), psnr.end());
        s.meets_target = s.median_psnr >= kTargetMedianPsnr &&
                         s.min_coverage_agreement >= kTargetCoverageAgreement;
    }
    return s;
}

json summaryJson(const CheckSummary& s) {
    return {{"pairs", s.pairs},          {"median_psnr_db", s.median_psnr},
            {"min_psnr_db", s.min_psnr}, {"min_coverage_agreement", s.min_coverage_agreement},
            {"max_error", s.max_error},  {"meets_target", s.meets_target}};
}

json pairJson(const PairResult& r) {
    const PairMetrics& m = r.metrics;
    json j = r.pair.toJson();
    j.update(json{{"grazing", r.grazing},
                  {"mse", m.mse},
                  {"psnr_db", m.psnr()},
                  {"max_error", m.max_error},
                  {"coverage_agreement", m.coverageAgreement()},
                  {"pixels", m.pixels},
                  {"both_covered", m.both_covered},
                  {"gl_covered", m.gl_covered},
                  {"embree_covered", m.embree_covered},
                  {"gl_seconds", r.gl_seconds},
                  {"embree_seconds", r.embree_seconds},
                  {"image", r.image.empty() ? json(nullptr) : json(r.image)}});
    if (r.discretization) {
        j["light"] = "environment";
        j["discretization"] = {{"mse", r.discretization->mse},
                               {"psnr_db", r.discretization->psnr()},
                               {"max_error", r.discretization->max_error},
                               {"converged_noise_mse", r.converged_noise_mse},
                               {"converged_seconds", r.converged_seconds}};
    }
    return j;
}

}  // namespace

std::string ViewLightPair::text() const {
    return formatDegrees(view_theta) + "," + formatDegrees(view_phi) + ":" +
           formatDegrees(light_theta) + "," + formatDegrees(light_phi);
}

bool ViewLightPair::inHemisphere() const {
    return view_theta >= 0.0f && view_theta < 90.0f && light_theta >= 0.0f &&
           light_theta <= 90.0f && std::isfinite(view_phi) && std::isfinite(light_phi);
}

ViewLightPair ViewLightPair::wrapped() const {
    return {view_theta, wrapDegrees360(view_phi), light_theta, wrapDegrees360(light_phi)};
}

Direction ViewLightPair::view() const {
    return {radians(view_theta), radians(view_phi)};
}

Direction ViewLightPair::light() const {
    return {radians(light_theta), radians(light_phi)};
}

std::string ViewLightPair::imageName(const char* prefix, size_t index) const {
    char name[160];
    std::snprintf(name, sizeof(name), "%s_%02zu_v%s_%s_l%s_%s.png", prefix, index,
                  formatDegrees(view_theta).c_str(), formatDegrees(view_phi).c_str(),
                  formatDegrees(light_theta).c_str(), formatDegrees(light_phi).c_str());
    return name;
}

json ViewLightPair::toJson() const {
    return {{"view", {{"theta", view_theta}, {"phi", view_phi}}},
            {"light", {{"theta", light_theta}, {"phi", light_phi}}}};
}

std::vector<ViewLightPair> parsePairs(const std::string& text) {
    std::vector<ViewLightPair> pairs;
    size_t start = 0;
    while (start <= text.size()) {
        const size_t end = std::min(text.find(';', start), text.size());
        const std::string item = text.substr(start, end - start);
        start = end + 1;
        if (item.empty() && end == text.size() && !pairs.empty()) break;  // trailing ';'
        const auto colon = item.find(':');
        if (colon == std::string::npos)
            throw Error("--pairs: '" + item + "': expected VT,VP:LT,LP in degrees");
        ViewLightPair p;
        // makeCamera needs the view above the horizon; a light may graze it
        parseDirection(item.substr(0, colon), item, "view", 90.0f, false, &p.view_theta,
                       &p.view_phi);
        parseDirection(item.substr(colon + 1), item, "light", 90.0f, true, &p.light_theta,
                       &p.light_phi);
        pairs.push_back(p);
    }
    return pairs;
}

std::vector<ViewLightPair> defaultPairs() {
    // Every view is one of the 81 (core/directions.h: phi steps of 60, 30, 20, 18 and 15
    // degrees on the rings 17 .. 85), and so are the lights but four, which fall between the
    // set's azimuths: 51,90, 68,120, 17,210 and 51,330. Neither renderer looks the set up (the
    // relief renderer and the tracer take any direction), so those need not be on it.
    return {
        {0, 0, 0, 0},      {0, 0, 51, 90},     {0, 0, 85, 210},     // theta_v 0
        {17, 0, 34, 180},  {17, 120, 68, 120}, {17, 240, 85, 330},  // 17
        {34, 30, 17, 210}, {34, 150, 51, 330}, {34, 270, 85, 90},   // 34
        {51, 0, 68, 180},  {51, 140, 34, 150}, {51, 260, 85, 60},   // 51
        {68, 36, 51, 220}, {68, 162, 85, 345}, {68, 270, 17, 60},   // 68
        {85, 0, 85, 180},  {85, 105, 34, 270}, {85, 225, 68, 36},   // 85
    };
}

std::vector<ViewLightPair> defaultCurvedPairs() {
    // (view theta, phi : light theta, phi), world degrees. Angles between view and light:
    // 40, 12, 68, 48, 68, 115, 76, 71 degrees: lights near the camera (few shadows), from the
    // side (the terminator, long relief shadows) and one from behind (a lit rim).
    return {
        {0, 0, 40, 30},     {20, 45, 30, 60},  {30, 200, 70, 120}, {45, 120, 30, 200},
        {60, 300, 60, 220}, {70, 30, 45, 210}, {80, 160, 60, 240}, {85, 250, 30, 190},
    };
}

json sceneJson(const Scene& scene, const std::string& file,
               const std::vector<std::string>& overrides) {
    return {{"file", file},
            {"name", scene.name},
            {"overrides", overrides},
            {"height_samples", {scene.height.width, scene.height.height}},
            {"depth", scene.depth},
            {"tiled", scene.tiled},
            {"shadows", scene.shadows}};
}

void createOutputFolder(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw Error("-o " + dir.string() + ": cannot create the folder" +
                    (ec ? " (" + ec.message() + ")" : ""));
}

namespace {

// The validated options: base, image side and samples per pixel side.
struct CheckPlan {
    bool curved = false;
    int size = 0;  // image side in pixels
    int k = 1;     // spp = k x k
};

CheckPlan validate(const Scene& scene, const std::vector<ViewLightPair>& pairs,
                   const CheckOptions& options) {
    if (pairs.empty()) throw Error("no view/light pairs to check");
    CheckPlan plan;
    plan.curved = scene.base != BaseShape::Plane;
    if (options.environment && plan.curved)
        throw Error("--environment: curved bases are lit by the directional light only");
    if (options.environment && !scene.environment)
        throw Error(
            "--environment needs a scene with light.environment (e.g. --set "
            "light.environment.generator=sky)");
    plan.size = options.size > 0 ? options.size
                : plan.curved    ? kCurvedCheckSize
                                 : scene.btf.resolution;
    if (!kCheckSize.admits(plan.size))
        throw Error("--size must be in " + rangeText(kCheckSize) + ", got " +
                    std::to_string(plan.size));
    if (!kCheckSpp.admits(options.spp))
        throw Error("--spp must be in " + rangeText(kCheckSpp) + ", got " +
                    std::to_string(options.spp));
    for (const ViewLightPair& p : pairs)
        if (!p.inHemisphere()) throw Error("pair " + p.text() + " outside the hemisphere");
    plan.k = sampleGridSide(options.spp);
    if (plan.k == 0)
        throw Error("--spp must be a square number (k x k samples per pixel), got " +
                    std::to_string(options.spp));
    if (!kCheckDrawnSide.admits(plan.size * plan.k))
        throw Error("--size x sqrt(--spp) must be at most " + std::to_string(kCheckDrawnSide.max) +
                    ", got " + std::to_string(plan.size * plan.k));
    return plan;
}

// The GL relief renderer and the Embree tracer of one check, set up once: the flat tracer
// renders rectified BTF images, a curved base has its own ground truth.
class CheckRenderers {
public:
    // `scene`: the check's own (checkScene). Throws Error without EGL / GL 4.5.
    CheckRenderers(const Scene& scene, const CheckPlan& plan, const CheckOptions& options)
        : plan_(plan),
          gl_(surfacePackage(scene)),
          scene_(scene),
          environment_(options.environment) {
        if (plan.curved)
            curved_tracer_.emplace(scene);
        else
            tracer_.emplace(scene);
        curved_options_.shadow_reach = options.shadow_reach;
    }

    // Flat: the synthesizer's rectified framing; curved: the orbit camera around the object
    // (light and view world directions, z up). Both at k x size pixels.
    Camera camera(const Direction& view) const {
        ViewSpec spec;
        spec.theta = view.theta;
        spec.phi = view.phi;
        spec.rectified = !plan_.curved;
        spec.width = spec.height = plan_.size * plan_.k;
        return gl_.camera(spec);
    }

    Image gl(const Camera& camera, const Direction& light, RenderSettings settings) {
        settings.mode = RenderMode::Relief;
        settings.light = light.vector();
        settings.shadows = true;  // and only if the scene has them (render_settings.h)
        if (environment_) {
            settings.environment = scene_.environment;
            settings.directional = false;
        }
        return resolveSamples(gl_.render(camera, settings), plan_.k, plan_.k);
    }

    Image embree(const Camera& camera, const Direction& view, const Direction& light) const {
        if (environment_)
            return resolveSamples(renderDiscretizedEnvironmentImage(scene_, view), plan_.k,
                                  plan_.k);
        if (!plan_.curved)
            return resolveSamples(tracer_->renderImage(view, light), plan_.k, plan_.k);
        CurvedCamera cc;
        cc.eye = camera.eye;
        cc.inv_view_proj = camera.inv_view_proj;
        cc.width = camera.width;
        cc.height = camera.height;
        return resolveSamples(curved_tracer_->render(cc, light.vector(), curved_options_), plan_.k,
                              plan_.k);
    }

    // The converged Embree image under the environment, with Monte Carlo seed `seed`.
    Image converged(const Direction& view, uint64_t seed) const {
        Scene scene = scene_;
        scene.btf.seed = seed;
        return resolveSamples(renderEnvironmentImage(scene, view), plan_.k, plan_.k);
    }

    const HeadlessRenderer& glRenderer() const { return gl_; }
    const CurvedTracer* curvedTracer() const { return curved_tracer_ ? &*curved_tracer_ : nullptr; }

private:
    CheckPlan plan_;
    HeadlessRenderer gl_;
    std::optional<Tracer> tracer_;
    std::optional<CurvedTracer> curved_tracer_;
    CurvedTraceOptions curved_options_;
    Scene scene_;
    bool environment_;
};

// Both images of pair number `index`, their metrics and (with an output folder) the picture.
PairResult checkPair(CheckRenderers& renderers, const ViewLightPair& pair, size_t index,
                     const CheckPlan& plan, const CheckOptions& options) {
    PairResult r;
    r.pair = pair.wrapped();
    r.grazing = !plan.curved && pair.view_theta >= kGrazingViewTheta;
    const Direction view = r.pair.view(), light = r.pair.light();
    Timer timer;
    const Camera camera = renderers.camera(view);
    const Image gl_image = renderers.gl(camera, light, options.gl);
    r.gl_seconds = timer.seconds();
    timer.reset();
    const Image embree_image = renderers.embree(camera, view, light);
    r.embree_seconds = timer.seconds();

    r.metrics = compareRenders(gl_image, embree_image);
    if (options.environment) {
        // Two seeds of the converged image: their MSE / 2 is its own noise.
        timer.reset();
        const Image converged = renderers.converged(view, 0);
        r.converged_seconds = timer.seconds();
        r.discretization = compareRenders(embree_image, converged);
        r.converged_noise_mse = 0.5 * compareRenders(converged, renderers.converged(view, 1)).mse;
    }
    logVerbose("btf-check: " + pair.text() + ": PSNR " + std::to_string(r.metrics.psnr()) +
               " dB, coverage agreement " + std::to_string(r.metrics.coverageAgreement()));
    if (!options.output_dir.empty()) {
        r.image = r.pair.imageName("pair", index);
        // panels of at least 192 pixels, so small checks stay legible
        const int scale = std::max(1, 192 / plan.size);
        writeImage(
            options.output_dir / r.image,
            sideBySide(gl_image, embree_image, differenceImage(gl_image, embree_image), scale));
    }
    return r;
}

json cameraJson(const CheckRenderers& renderers, const CheckPlan& plan) {
    if (!plan.curved) return {{"kind", "rectified (thesis eq. 3.9)"}};
    // The framing does not depend on the view direction: one orbit describes every pair.
    const OrbitView orbit = renderers.glRenderer().orbit(ViewSpec{});
    return {{"kind", "orbit (perspective) around the centre, world z up"},
            {"distance", orbit.distance},
            {"fovy_degrees", degrees(orbit.fovy)},
            {"target", {orbit.target.x, orbit.target.y, orbit.target.z}}};
}

json baseJson(const Scene& scene, const CurvedTracer& tracer, ShadowReach reach) {
    const BaseSurface& base = tracer.base();
    return {{"shape", toString(scene.base)},
            {"params", scene.base_params},
            {"height_scale", base.heightScale()},
            {"bounding_radius", base.boundingRadius(scene.depth)},
            {"embree_triangles", tracer.triangleCount()},
            {"shadow_reach", reach == ShadowReach::Object
                                 ? "object (the whole closed surface shadows)"
                                 : "volume (shadow rays end where they leave the "
                                   "relief volume, as the GL renderer's)"},
            {"directions",
             "view = orbit camera direction around the centre, light = "
             "toward the light; world space, z up"},
            {"grazing", "not used: every view holds its silhouette"}};
}

json metricsJson() {
    return {{"rgb", "over pixels both renderers cover; MSE = mean over those pixels and RGB"},
            {"psnr_peak", 1.0},
            {"psnr_cap_db", 200.0},
            {"coverage_threshold", kCoverageThreshold},
            {"grazing_view_theta", kGrazingViewTheta},
            {"angles", "degrees"},
            {"difference_image",
             {{"panels", "GL | Embree | difference (radiance panels sRGB, empty pixels dark grey)"},
              {"scale",
               "log10 |error| (max over RGB) from black at " + formatDegrees(kDiffScaleLow) +
                   " through blue, cyan, green, yellow to red at " + formatDegrees(kDiffScaleHigh)},
              {"gl_only", "magenta"},
              {"embree_only", "white"},
              {"neither", "dark grey"}}}};
}

// --environment: the sky, and the discretization's accuracy over the pairs away from grazing.
json environmentJson(const CheckResult& result, const Scene& scene) {
    std::vector<double> psnr, noise;
    for (const PairResult& r : result.pairs) {
        if (r.grazing || !r.discretization) continue;
        psnr.push_back(r.discretization->psnr());
        noise.push_back(r.converged_noise_mse);
    }
    return {{"map", scene.json["light"]["environment"]},
            {"rotation_degrees", degrees(scene.environment->rotation())},
            {"samples", scene.environment_samples},
            {"gl", "relief, the sky on the 81 light directions (one shadow ray each)"},
            {"embree", "the same discretization (synth/env_trace.h)"},
            {"discretization",
             {{"compares", "Embree discretized vs Embree converged (MIS), away from grazing"},
              {"median_psnr_db", median(psnr)},
              {"min_psnr_db", psnr.empty() ? 0.0 : *std::min_element(psnr.begin(), psnr.end())},
              {"median_converged_noise_mse", median(noise)}}}};
}

// What check.json holds. `scene`: the check's own (checkScene).
json checkJson(const CheckResult& result, const Scene& scene, const CheckRenderers& renderers,
               const CheckPlan& plan, const CheckOptions& options) {
    json j;
    j["command"] = "btf-check";
    j["scene"] = sceneJson(scene, options.scene_file, options.overrides);
    j["scene"]["diffuse_model"] = toString(scene.diffuse_model);
    j["scene"]["specular_model"] = toString(scene.specular_model);
    j["scene"]["effective"] = scene.json;
    j["settings"] = {{"size", plan.size},
                     {"spp", options.spp},
                     {"samples", "k x k pixel-centre samples per pixel, both sides, k = sqrt(spp)"},
                     {"bounces", 0},
                     {"cone_steps", options.gl.cone_steps},
                     {"binary_steps", options.gl.binary_steps},
                     {"shadow_steps", options.gl.shadow_steps},
                     {"camera", cameraJson(renderers, plan)}};
    if (const CurvedTracer* tracer = renderers.curvedTracer())
        j["base"] = baseJson(scene, *tracer, options.shadow_reach);
    if (options.environment) j["environment"] = environmentJson(result, scene);
    j["metrics"] = metricsJson();
    j["pairs"] = json::array();
    for (const PairResult& r : result.pairs) j["pairs"].push_back(pairJson(r));
    j["overall"] = {{"away_from_grazing", summaryJson(result.away_from_grazing)},
                    {"all", summaryJson(result.all)}};
    j["targets"] = {{"median_psnr_db", kTargetMedianPsnr},
                    {"min_coverage_agreement", kTargetCoverageAgreement},
                    {"over", "pairs away from grazing views"},
                    {"met", result.away_from_grazing.meets_target}};
    return j;
}

}  // namespace

CheckResult runCheck(const Scene& scene_in, const std::vector<ViewLightPair>& pairs,
                     const CheckOptions& options) {
    const CheckPlan plan = validate(scene_in, pairs, options);
    // Direct light only on both sides (the GL renderer has no interreflection). Both render
    // (k size)^2 images with one ray per pixel centre, so they sample the same points: the
    // tracer's own spp > 1 jitters its samples (Monte Carlo noise, not disagreement).
    Scene scene = scene_in;
    scene.bounces = 0;
    scene.btf.resolution = plan.size * plan.k;
    scene.btf.spp = 1;

    Timer setup;
    CheckRenderers renderers(scene, plan, options);
    logVerbose("btf-check: set up GL and Embree in " + std::to_string(setup.seconds()) + " s");
    const bool write = !options.output_dir.empty();
    if (write) createOutputFolder(options.output_dir);

    CheckResult result;
    result.size = plan.size;
    result.spp = options.spp;
    std::optional<Progress> progress;
    if (options.progress) progress.emplace("check", pairs.size());
    for (size_t i = 0; i < pairs.size(); ++i) {
        result.pairs.push_back(checkPair(renderers, pairs[i], i, plan, options));
        if (progress) progress->advance();
    }
    if (progress) progress->finish();

    result.away_from_grazing = summarize(result.pairs, true);
    result.all = summarize(result.pairs, false);
    result.json = checkJson(result, scene, renderers, plan, options);
    if (write) writeTextAtomic(options.output_dir / "check.json", result.json.dump(2) + "\n");
    return result;
}

}  // namespace btf
