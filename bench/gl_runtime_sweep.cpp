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
#include "core/limits.h"
#include "core/log.h"
#include "core/math.h"
#include "core/names.h"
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
#include <optional>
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
    RenderMode mode;  // Btf or Relief; the JSON's "kind" is its name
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
    if (config.mode == RenderMode::Btf) {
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
    if (config.mode == RenderMode::Relief)
        return "relief " + std::to_string(config.steps) + " steps";
    const auto& c = config.components;
    return std::string("btf ") + toString(config.interpolation) + " " + std::to_string(c[0]) + "/" +
           std::to_string(c[1]) + "/" + std::to_string(c[2]);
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

struct Options {
    std::string scene_name = "stones", out, pair_set = "all";
    int resolution = 64, height_size = 512, width = 1024, height = 768, frames = 2, rounds = 3;
    int threads = 0;
    std::pair<float, float> view{45.0f, 30.0f}, light{30.0f, 45.0f};
    std::vector<std::array<int, 3>> presets = {{16, 4, 4}, {8, 2, 2}, {4, 1, 1}};
    std::vector<int> steps = {16, 32, 64, 128, 256, 1024};
};

// --size WxH into `o`.
void parseSize(const std::string& s, Options& o) {
    const auto x = s.find('x');
    if (x == std::string::npos) throw Error("--size: '" + s + "' is not WxH");
    o.width = parseCount(s.substr(0, x), "--size", 1, 8192);
    o.height = parseCount(s.substr(x + 1), "--size", 1, 8192);
}

// Applies the flag at argv[i] (and its value, advancing i); false for an unknown flag or one
// missing its value.
bool parseFlag(Options& o, int argc, char** argv, int& i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) return false;
    const std::string value = argv[++i];
    if (arg == "--scene")
        o.scene_name = value;
    else if (arg == "--resolution")
        o.resolution = parseCount(value, "--resolution", kResolution);
    else if (arg == "--height-size")
        o.height_size = parseCount(value, "--height-size", kHeightSize);
    else if (arg == "--size")
        parseSize(value, o);
    else if (arg == "--frames")
        o.frames = parseCount(value, "--frames", 1, 1000);
    else if (arg == "--rounds")
        o.rounds = parseCount(value, "--rounds", 1, 100);
    else if (arg == "--view")
        o.view = parseAngles(value, "--view");
    else if (arg == "--light")
        o.light = parseAngles(value, "--light");
    else if (arg == "--presets") {
        o.presets.clear();
        for (const std::string& p : split(value, ';')) o.presets.push_back(parsePreset(p, arg));
    } else if (arg == "--steps") {
        o.steps.clear();
        for (const std::string& n : split(value, ','))
            o.steps.push_back(parseCount(n, "--steps", 1, 65536));
    } else if (arg == "--pairs") {
        o.pair_set = value;
        if (value != "on" && value != "between" && value != "all")
            throw Error("--pairs: '" + value + "' (on, between or all)");
    } else if (arg == "--threads")
        o.threads = parseCount(value, "--threads", 1, 1024);
    else if (arg == "-o" || arg == "--out")
        o.out = value;
    else
        return false;
    return true;
}

// The flags, or nullopt after printing the usage line.
std::optional<Options> parseOptions(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i)
        if (!parseFlag(o, argc, argv, i)) {
            usage();
            return std::nullopt;
        }
    if (o.presets.empty()) throw Error("--presets: no preset");
    return o;
}

// The package holds the most components any preset asks for, per channel.
std::array<int, 3> packageComponents(const std::vector<std::array<int, 3>>& presets) {
    std::array<int, 3> most{0, 0, 0};
    for (const auto& p : presets)
        for (int c = 0; c < 3; ++c) most[c] = std::max(most[c], p[c]);
    return most;
}

Scene loadSweepScene(const Options& o, const std::array<int, 3>& components) {
    Scene scene =
        loadScene(fs::path(BTF_SOURCE_DIR) / "scenes" / (o.scene_name + ".json"),
                  {"btf.resolution=" + std::to_string(o.resolution), "btf.spp=1",
                   "height.size=" + std::to_string(o.height_size), "btf.mean=fit",
                   "btf.components=" + std::to_string(components[0]) + "/" +
                       std::to_string(components[1]) + "/" + std::to_string(components[2])});
    scene.bounces = 0;  // the GL relief renderer has no interreflection (check/check.h)
    return scene;
}

std::vector<Pair> selectPairs(const std::string& pair_set) {
    std::vector<Pair> pairs;
    for (const Pair& p : kPairs)
        if (pair_set == "all" || p.on_set == (pair_set == "on")) pairs.push_back(p);
    return pairs;
}

// The Embree references, once per pair.
std::vector<Image> renderReferences(const Tracer& tracer, const std::vector<Pair>& pairs) {
    std::vector<Image> references;
    for (const Pair& p : pairs)
        references.push_back(tracer.renderImage({radians(p.view_theta), radians(p.view_phi)},
                                                {radians(p.light_theta), radians(p.light_phi)}));
    return references;
}

// The floor under every BTF error on the set: the package's own CPU reconstruction
// (core/package.h, all its components, direct mean) against the same references, with the
// references' coverage (the package does not know which pixels are empty).
std::vector<PairMetrics> floorMetrics(const Package& package, const std::vector<Pair>& pairs,
                                      const std::vector<Image>& references) {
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
    return floor;
}

// Every interpolation at every preset, then the relief renderer at every step count.
std::vector<Config> makeConfigs(const Options& o) {
    std::vector<Config> configs;
    for (const Interpolation i :
         {Interpolation::Nearest, Interpolation::Mean, Interpolation::Full, Interpolation::Fit})
        for (const auto& p : o.presets) configs.push_back({RenderMode::Btf, i, p, 0});
    for (const int n : o.steps)
        configs.push_back({RenderMode::Relief, Interpolation::Full, {-1, -1, -1}, n});
    return configs;
}

// One configuration's errors against the references over every pair, rendered in the
// rectified framing at R x R.
json measureErrors(const Config& config, HeadlessRenderer& gl, const std::vector<Pair>& pairs,
                   const std::vector<Image>& references, int resolution) {
    const PackageInfo& info = gl.textures().info();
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
        {"kind", toString(config.mode)},
        {"error",
         {{"on", errorJson(on)}, {"between", errorJson(between)}, {"all", errorJson(all)}}}};
    if (config.mode == RenderMode::Btf) {
        entry["interpolation"] = toString(config.interpolation);
        entry["components"] = config.components;
    } else {
        entry["steps"] = config.steps;
    }
    return entry;
}

// Frame times in rounds, every configuration once per round: on a shared machine the load
// drifts over seconds, and interleaving spreads it over all configurations alike instead of
// favouring whichever ran in a quiet moment. Adds "timing" to each of `results`.
void timeConfigs(const std::vector<Config>& configs, HeadlessRenderer& gl, const Options& o,
                 json& results) {
    ViewSpec timing_view;
    timing_view.theta = radians(o.view.first);
    timing_view.phi = radians(o.view.second);
    timing_view.width = o.width;
    timing_view.height = o.height;
    const Camera timing_camera = makeCamera(gl.textures().info(), timing_view);
    std::vector<std::vector<FrameTiming>> timings(configs.size());
    for (int round = 0; round < o.rounds; ++round)
        for (size_t k = 0; k < configs.size(); ++k) {
            RenderSettings settings = renderSettings(configs[k]);
            settings.light = Direction{radians(o.light.first), radians(o.light.second)}.vector();
            timings[k].push_back(gl.time(timing_camera, settings, o.frames));
        }
    for (size_t k = 0; k < configs.size(); ++k) {
        results[k]["timing"] = timingJson(timings[k]);
        std::fprintf(stderr, "%s: MSE %.3g (between %.3g), %.1f ms\n",
                     configName(configs[k]).c_str(),
                     results[k]["error"]["all"]["mse"].get<double>(),
                     results[k]["error"]["between"]["mse"].get<double>(),
                     results[k]["timing"]["median_ms"].get<double>());
    }
}

json pairsJson(const std::vector<Pair>& pairs) {
    json list = json::array();
    for (const Pair& p : pairs)
        list.push_back({{"view", {p.view_theta, p.view_phi}},
                        {"light", {p.light_theta, p.light_phi}},
                        {"set", p.on_set ? "on" : "between"}});
    return list;
}

json settingsJson(const Options& o, const std::array<int, 3>& package_components) {
    return {{"scene", o.scene_name},
            {"resolution", o.resolution},
            {"height_size", o.height_size},
            {"package_components", package_components},
            {"size", {o.width, o.height}},
            {"frames", o.frames},
            {"rounds", o.rounds},
            {"view", {o.view.first, o.view.second}},
            {"light", {o.light.first, o.light.second}},
            {"threads", o.threads},
            {"error",
             "MSE over pixels both renderers cover, RGB, rectified R x R, against "
             "Embree at 1 spp; mean over the pairs of each set"},
            {"timing",
             "orbit camera at view, lod 0 for the BTF, glFinish per frame; rounds x (1 "
             "untimed + frames timed) per configuration, interleaved"}};
}

int run(int argc, char** argv) {
    const std::optional<Options> options = parseOptions(argc, argv);
    if (!options) return 2;
    const Options& o = *options;
    const auto limit = bench::limitThreads(o.threads);
    setLogLevel(LogLevel::Quiet);

    const std::array<int, 3> package_components = packageComponents(o.presets);
    const Scene scene = loadSweepScene(o, package_components);
    Timer timer;
    const Tracer tracer(scene);
    const RawBtf raw = tracer.traceBtf({false, {}, nullptr});
    const double trace_seconds = timer.seconds();
    timer.reset();
    const CompressedBtf btf = compressBtf(raw, scene.btf);
    const double compress_seconds = timer.seconds();
    const Package package = packBtf(btf, scene);
    HeadlessRenderer gl(package);

    const std::vector<Pair> pairs = selectPairs(o.pair_set);
    timer.reset();
    const std::vector<Image> references = renderReferences(tracer, pairs);
    const double reference_seconds = timer.seconds();
    const std::vector<PairMetrics> floor = floorMetrics(package, pairs, references);

    // Errors, one configuration at a time; then the frame times.
    const std::vector<Config> configs = makeConfigs(o);
    json results = json::array();
    for (const Config& config : configs)
        results.push_back(measureErrors(config, gl, pairs, references, o.resolution));
    timeConfigs(configs, gl, o, results);

    const json result = {{"bench", "gl_runtime_sweep"},
                         {"renderer", gl.context().renderer()},
                         {"settings", settingsJson(o, package_components)},
                         {"seconds",
                          {{"trace", trace_seconds},
                           {"compress", compress_seconds},
                           {"references", reference_seconds},
                           {"upload", gl.uploadSeconds()}}},
                         {"pairs", pairsJson(pairs)},
                         {"package_reconstruction", {{"on", errorJson(floor)}}},
                         {"configs", results},
                         {"textures", textureJson(gl.textures().textures())}};
    bench::writeJson(result, o.out, 1);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return bench::guardedMain("bench-gl_runtime_sweep", run, argc, argv);
}
