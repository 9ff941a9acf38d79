// Runtime accuracy against frame time (thesis 5.2, 5.4): the BTF renderer's direction
// interpolations (nearest, mean-only, full 9-tap, fitted mean; thesis 4.1.4) at several
// component presets, and the relief renderer at several step counts, each measured as the
// error of its image against Embree and as the time of a frame. Also the thesis's table 5.2
// (fps at lod 0) and table 5.3 (texture bytes) for the same package.
//
// The scene is traced, compressed with btf.mean = fit (the package then holds both the
// direct mean and the fit, so every interpolation runs on it) and packed in memory. Error:
// every view/light pair is rendered by the GL renderer in the synthesizer's rectified framing
// at R x R (the BTF's own resolution, one fragment per pixel centre, lod forced to 0) and by
// the Embree tracer (Tracer::renderImage, 1 spp: the same pixel centres, and the same
// tracer that made the BTF), and compared over the pixels both cover (check/compare.h). Pairs
// come in two sets: "on" (both directions of the 81, where only the compression errs) and
// "between" (both directions between the 81, where the interpolation matters too). The
// package's own CPU reconstruction (core/package.h reconstructImage) against the same
// references on the set is the floor under every BTF error there. Frame time:
// HeadlessRenderer::time (each frame ended by glFinish, one untimed warm-up frame) at --size
// from an orbit camera at --view, lod 0 for the BTF; --rounds rounds, every configuration
// once per round, so that the drifting load of a shared machine spreads over all of them.
//
//   bench-gl_runtime_sweep [--scene NAME] [--resolution R] [--height-size N] [--size WxH]
//                          [--frames N] [--rounds N] [--view T,P] [--light T,P]
//                          [--presets Y,CB,CR;...] [--steps N,...] [--pairs on|between|all]
//                          [--threads N] [-o FILE.json]
//
// Defaults: stones, R = 64, 512^2 height map, 1024x768, 3 rounds of 2 frames, view 45,30,
// light 30,45, presets 16/4/4, 8/2/2, 4/1/1, relief steps 16 .. 1024. The package is 16/4/4
// (the largest preset asked for), so a smaller preset is the runtime's
// RenderSettings::components on the same package, as the thesis's table 5.2 reads 8/2/2.
// Writes JSON (stdout or FILE, atomically); the thesis's figures are not in it
// (scripts/report/runtime.py adds them).
#include "bench/bench_util.h"
#include "check/compare.h"
#include "core/degrees.h"
#include "core/directions.h"
#include "core/error.h"
#include "core/log.h"
#include "core/math.h"
#include "core/package_surface.h"
#include "core/scene.h"
#include "runtime/gl_context.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "synth/compress.h"
#include "synth/pack.h"
#include "synth/trace.h"

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

using namespace btf;
using btf::bench::parseCount;
using btf::bench::parsePreset;
using btf::bench::split;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Pair {
    float view_theta, view_phi, light_theta, light_phi;  // degrees
    bool on_set;
};

// On the set: directions of the 81 (phi steps 60, 30, 20, 18 on the rings 17 .. 68), away
// from grazing views. Between: off the set, every theta halfway between two rings and every
// phi between two of the steps of both rings, so each lookup blends three directions.
const Pair kPairs[] = {
    {0, 0, 51, 80, true},           {17, 120, 68, 126, true},       {34, 30, 17, 240, true},
    {51, 0, 68, 180, true},         {51, 140, 34, 150, true},       {68, 36, 51, 220, true},
    {8.5f, 30, 42.5f, 75, false},   {25.5f, 45, 59.5f, 190, false}, {42.5f, 105, 25.5f, 285, false},
    {59.5f, 190, 42.5f, 10, false}, {25.5f, 255, 76.5f, 40, false}, {42.5f, 345, 8.5f, 135, false},
};

// Index of a direction of the set given in degrees; Error if it is not one of the 81.
int setIndex(float theta_deg, float phi_deg) {
    const int index = nearestDirection(radians(theta_deg), radians(phi_deg));
    const glm::vec3 w = Direction{radians(theta_deg), radians(phi_deg)}.vector();
    // 1e-6 in the dot product: about 0.08 degrees, far below the set's smallest step (15)
    if (glm::dot(w, direction(index).vector()) < 1.0f - 1e-6f)
        throw Error("pair direction " + std::to_string(theta_deg) + "," + std::to_string(phi_deg) +
                    " is not one of the 81");
    return index;
}

struct Config {
    std::string kind;  // "btf" or "relief"
    Interpolation interpolation = Interpolation::Full;
    std::array<int, 3> components{-1, -1, -1};
    int steps = 0;
};

std::pair<float, float> parseAngles(const std::string& text, const char* what) {
    const auto angles = parseDegreePair(text);
    if (!angles || !(angles->first >= 0.0f && angles->first < 90.0f))
        throw Error(std::string(what) + ": '" + text +
                    "' is not THETA,PHI in degrees, theta in [0, 90)");
    return *angles;
}

// Over the rounds: the median of the rounds' median frames, the fastest frame of all, and
// fps from that median.
json timingJson(const std::vector<FrameTiming>& rounds) {
    std::vector<double> medians;
    double fastest = rounds.front().min_ms;
    for (const FrameTiming& t : rounds) {
        medians.push_back(t.median_ms);
        fastest = std::min(fastest, t.min_ms);
    }
    std::sort(medians.begin(), medians.end());
    const double median = medians[medians.size() / 2];
    json per_round = json::array();
    for (const FrameTiming& t : rounds) per_round.push_back(t.median_ms);
    return {{"rounds", rounds.size()},
            {"frames_per_round", rounds.front().frames},
            {"median_ms", median},
            {"min_ms", fastest},
            {"round_median_ms", per_round},
            // a frame takes at least a timer tick; the guard only keeps the JSON finite
            {"fps", 1000.0 / std::max(median, 1e-6)}};
}

RenderSettings renderSettings(const Config& config) {
    RenderSettings settings;
    if (config.kind == "btf") {
        settings.mode = RenderMode::Btf;
        settings.interpolation = config.interpolation;
        settings.components = config.components;
        settings.lod = 0.0f;
    } else {
        settings.mode = RenderMode::Relief;
        settings.cone_steps = settings.shadow_steps = config.steps;
    }
    return settings;
}

std::string configName(const Config& config) {
    if (config.kind == "relief") return "relief " + std::to_string(config.steps) + " steps";
    const auto& c = config.components;
    return std::string("btf ") + interpolationName(config.interpolation) + " " +
           std::to_string(c[0]) + "/" + std::to_string(c[1]) + "/" + std::to_string(c[2]);
}

// Mean MSE and coverage agreement over a set of pair metrics.
json errorJson(const std::vector<PairMetrics>& metrics) {
    double mse = 0, agreement = 0, worst = 0;
    for (const PairMetrics& m : metrics) {
        mse += m.mse;
        agreement += m.coverageAgreement();
        worst = std::max(worst, m.mse);
    }
    // An empty set has no error; 0 keeps the JSON finite (its "pairs" says 0).
    const double n = metrics.empty() ? 1.0 : double(metrics.size());
    return {{"pairs", metrics.size()},
            {"mse", mse / n},
            {"max_pair_mse", worst},
            {"coverage_agreement", agreement / n}};
}

void usage() {
    std::fprintf(
        stderr,
        "usage: bench-gl_runtime_sweep [--scene NAME] [--resolution R] "
        "[--height-size N] [--size WxH] [--frames N] [--rounds N] [--view T,P] [--light T,P] "
        "[--presets Y,CB,CR;...] [--steps N,...] [--pairs on|between|all] "
        "[--threads N] [-o FILE.json]\n");
}

int run(int argc, char** argv) {
    std::string scene_name = "stones", out, pair_set = "all";
    int resolution = 64, height_size = 512, width = 1024, height = 768, frames = 2, rounds = 3;
    int threads = 0;
    std::pair<float, float> view{45.0f, 30.0f}, light{30.0f, 45.0f};
    std::vector<std::array<int, 3>> presets = {{16, 4, 4}, {8, 2, 2}, {4, 1, 1}};
    std::vector<int> steps = {16, 32, 64, 128, 256, 1024};
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const bool has_value = i + 1 < argc;
        if (arg == "--scene" && has_value)
            scene_name = argv[++i];
        else if (arg == "--resolution" && has_value)
            resolution = parseCount(argv[++i], "--resolution", 8, 4096);
        else if (arg == "--height-size" && has_value)
            height_size = parseCount(argv[++i], "--height-size", 2, 16384);
        else if (arg == "--size" && has_value) {
            const std::string s = argv[++i];
            const auto x = s.find('x');
            if (x == std::string::npos) throw Error("--size: '" + s + "' is not WxH");
            width = parseCount(s.substr(0, x), "--size", 1, 8192);
            height = parseCount(s.substr(x + 1), "--size", 1, 8192);
        } else if (arg == "--frames" && has_value)
            frames = parseCount(argv[++i], "--frames", 1, 1000);
        else if (arg == "--rounds" && has_value)
            rounds = parseCount(argv[++i], "--rounds", 1, 100);
        else if (arg == "--view" && has_value)
            view = parseAngles(argv[++i], "--view");
        else if (arg == "--light" && has_value)
            light = parseAngles(argv[++i], "--light");
        else if (arg == "--presets" && has_value) {
            presets.clear();
            for (const std::string& p : split(argv[++i], ';'))
                presets.push_back(parsePreset(p, arg));
        } else if (arg == "--steps" && has_value) {
            steps.clear();
            for (const std::string& s : split(argv[++i], ','))
                steps.push_back(parseCount(s, "--steps", 1, 65536));
        } else if (arg == "--pairs" && has_value) {
            pair_set = argv[++i];
            if (pair_set != "on" && pair_set != "between" && pair_set != "all")
                throw Error("--pairs: '" + pair_set + "' (on, between or all)");
        } else if (arg == "--threads" && has_value)
            threads = parseCount(argv[++i], "--threads", 1, 1024);
        else if ((arg == "-o" || arg == "--out") && has_value)
            out = argv[++i];
        else {
            usage();
            return 2;
        }
    }
    if (presets.empty()) throw Error("--presets: no preset");
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0)
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      size_t(threads));
    setLogLevel(LogLevel::Quiet);

    // The package holds the most components any preset asks for, per channel.
    std::array<int, 3> package_components{0, 0, 0};
    for (const auto& p : presets)
        for (int c = 0; c < 3; ++c) package_components[c] = std::max(package_components[c], p[c]);
    Scene scene = loadScene(
        fs::path(BTF_SOURCE_DIR) / "scenes" / (scene_name + ".json"),
        {"btf.resolution=" + std::to_string(resolution), "btf.spp=1",
         "height.size=" + std::to_string(height_size), "btf.mean=fit",
         "btf.components=" + std::to_string(package_components[0]) + "/" +
             std::to_string(package_components[1]) + "/" + std::to_string(package_components[2])});
    scene.bounces = 0;  // the GL relief renderer has no interreflection (check/check.h)

    Timer timer;
    const Tracer tracer(scene);
    const RawBtf raw = tracer.traceBtf({false, {}, nullptr});
    const double trace_seconds = timer.seconds();
    timer.reset();
    const CompressedBtf btf = compressBtf(raw, scene.btf);
    const double compress_seconds = timer.seconds();
    const Package package = packBtf(btf, scene);
    HeadlessRenderer gl(package);
    const PackageInfo& info = gl.textures().info();

    std::vector<Pair> pairs;
    for (const Pair& p : kPairs)
        if (pair_set == "all" || p.on_set == (pair_set == "on")) pairs.push_back(p);
    // The Embree references, once per pair.
    std::vector<Image> references;
    timer.reset();
    for (const Pair& p : pairs)
        references.push_back(tracer.renderImage({radians(p.view_theta), radians(p.view_phi)},
                                                {radians(p.light_theta), radians(p.light_phi)}));
    const double reference_seconds = timer.seconds();

    // The floor under every BTF error on the set: the package's own CPU reconstruction
    // (core/package.h, all its components, direct mean) against the same references, with the
    // references' coverage (the package does not know which pixels are empty).
    std::vector<PairMetrics> floor;
    for (size_t i = 0; i < pairs.size(); ++i) {
        const Pair& p = pairs[i];
        if (!p.on_set) continue;
        const Image rgb = reconstructImage(package, setIndex(p.view_theta, p.view_phi),
                                           setIndex(p.light_theta, p.light_phi));
        Image rgba(rgb.width, rgb.height, 4);
        for (int y = 0; y < rgb.height; ++y)
            for (int x = 0; x < rgb.width; ++x) {
                for (int c = 0; c < 3; ++c) rgba.at(x, y, c) = rgb.at(x, y, c);
                rgba.at(x, y, 3) = references[i].at(x, y, 3);
            }
        floor.push_back(compareRenders(rgba, references[i]));
    }

    std::vector<Config> configs;
    for (const Interpolation i :
         {Interpolation::Nearest, Interpolation::Mean, Interpolation::Full, Interpolation::Fit})
        for (const auto& p : presets) configs.push_back({"btf", i, p, 0});
    for (const int n : steps) configs.push_back({"relief", Interpolation::Full, {-1, -1, -1}, n});

    ViewSpec timing_view;
    timing_view.theta = radians(view.first);
    timing_view.phi = radians(view.second);
    timing_view.width = width;
    timing_view.height = height;
    const Camera timing_camera = makeCamera(info, timing_view);

    // Errors, one configuration at a time.
    json results = json::array();
    for (const Config& config : configs) {
        RenderSettings settings = renderSettings(config);
        std::vector<PairMetrics> on, between, all;
        for (size_t i = 0; i < pairs.size(); ++i) {
            const Pair& p = pairs[i];
            ViewSpec spec;
            spec.theta = radians(p.view_theta);
            spec.phi = radians(p.view_phi);
            spec.rectified = true;
            spec.width = spec.height = resolution;
            settings.light = Direction{radians(p.light_theta), radians(p.light_phi)}.vector();
            const PairMetrics m =
                compareRenders(gl.render(makeCamera(info, spec), settings), references[i]);
            (p.on_set ? on : between).push_back(m);
            all.push_back(m);
        }
        json entry = {
            {"kind", config.kind},
            {"error",
             {{"on", errorJson(on)}, {"between", errorJson(between)}, {"all", errorJson(all)}}}};
        if (config.kind == "btf") {
            entry["interpolation"] = interpolationName(config.interpolation);
            entry["components"] = config.components;
        } else {
            entry["steps"] = config.steps;
        }
        results.push_back(entry);
    }

    // Frame times in rounds, every configuration once per round: on a shared machine the
    // load drifts over seconds, and interleaving spreads it over all configurations alike
    // instead of favouring whichever ran in a quiet moment.
    std::vector<std::vector<FrameTiming>> timings(configs.size());
    for (int round = 0; round < rounds; ++round)
        for (size_t k = 0; k < configs.size(); ++k) {
            RenderSettings settings = renderSettings(configs[k]);
            settings.light = Direction{radians(light.first), radians(light.second)}.vector();
            timings[k].push_back(gl.time(timing_camera, settings, frames));
        }
    for (size_t k = 0; k < configs.size(); ++k) {
        results[k]["timing"] = timingJson(timings[k]);
        std::fprintf(stderr, "%s: MSE %.3g (between %.3g), %.1f ms\n",
                     configName(configs[k]).c_str(),
                     results[k]["error"]["all"]["mse"].get<double>(),
                     results[k]["error"]["between"]["mse"].get<double>(),
                     results[k]["timing"]["median_ms"].get<double>());
    }

    json pair_list = json::array();
    for (const Pair& p : pairs)
        pair_list.push_back({{"view", {p.view_theta, p.view_phi}},
                             {"light", {p.light_theta, p.light_phi}},
                             {"set", p.on_set ? "on" : "between"}});
    const json result = {
        {"bench", "gl_runtime_sweep"},
        {"renderer", gl.context().renderer()},
        {"settings",
         {{"scene", scene_name},
          {"resolution", resolution},
          {"height_size", height_size},
          {"package_components", package_components},
          {"size", {width, height}},
          {"frames", frames},
          {"rounds", rounds},
          {"view", {view.first, view.second}},
          {"light", {light.first, light.second}},
          {"threads", threads},
          {"error",
           "MSE over pixels both renderers cover, RGB, rectified R x R, against "
           "Embree at 1 spp; mean over the pairs of each set"},
          {"timing",
           "orbit camera at view, lod 0 for the BTF, glFinish per frame; rounds x (1 "
           "untimed + frames timed) per configuration, interleaved"}}},
        {"seconds",
         {{"trace", trace_seconds},
          {"compress", compress_seconds},
          {"references", reference_seconds},
          {"upload", gl.uploadSeconds()}}},
        {"pairs", pair_list},
        {"package_reconstruction", {{"on", errorJson(floor)}}},
        {"configs", results},
        {"textures", textureJson(gl.textures().textures())}};

    bench::writeJson(result, out, 1);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return bench::guardedMain("bench-gl_runtime_sweep", run, argc, argv);
}
