// Compression accuracy against cost (thesis 5.3): reconstruction error by component preset
// for the thesis's five surfaces (table 5.4), by border mode on one surface (fig. 5.3), the
// mean encodings direct and fitted Blinn-Phong (5.3.2, fig. 5.4), each with what it costs:
// the package's size and the PCA's time.
//
// Each scene is traced once (synth/trace.h) and compressed once per setting
// (synth/compress.h). Errors are MSE over covered pixels of the full reconstruction (all
// levels + mean) against the traced images, per Y/Cb/Cr (table 5.4) and over RGB (fig.
// 5.3), as the thesis measures them. The sweep scene's runs use btf.mean = fit: the fit runs
// after the PCA and leaves it unchanged (compress.cpp), so one run gives both the direct and
// the fitted mean's error.
//
// Size: every run is packed (synth/pack.h) with the scene's relief map and textures, built
// once per scene; "bytes" are the parts as the runtime uploads them (packagePartBytes, the
// BTF's share being eigen + weight + mean), "file_bytes" the zip-compressed package written
// to a temporary file (the direct-mean package; the fit adds the 4 x 1 mean_fit part).
//
//   bench-components [--resolution R] [--spp N] [--height-size N] [--scenes a,b,...]
//                    [--presets Y,CB,CR;...] [--borders none,black,average,impute-N,...]
//                    [--border-presets Y,CB,CR;...] [--sweep-scene NAME] [--threads N]
//                    [-o FILE.json]
//
// Defaults: R = 64 (the thesis's), 1 spp, 512^2 height maps, the five thesis scenes, the
// thesis's presets 4/1/1 .. 20/8/8 plus 32/8/8, border average for every scene and all five
// border modes on the sweep scene (stones), the modes other than average at the
// --border-presets only (default: every preset). Writes JSON (stdout, or FILE atomically); the
// thesis's figures are not in it: scripts/report/compression.py sets them beside ours from
// thesis-figures.json.
#include "bench/bench_util.h"
#include "core/directions.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/log.h"
#include "core/math.h"
#include "core/names.h"
#include "core/package.h"
#include "core/package_surface.h"
#include "core/scene.h"
#include "synth/compress.h"
#include "synth/pack.h"
#include "synth/trace.h"

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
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

struct Border {
    BorderMode mode;
    int passes;
};

Border borderFlag(const std::string& text) {
    const auto border = btf::parseBorder(text);
    if (border && (border->first != BorderMode::Impute || kImputePasses.admits(border->second)))
        return {border->first, border->second};
    throw Error("--borders: unknown border mode '" + text +
                "' (none, black, average or impute-N with N in " + rangeText(kImputePasses) + ")");
}

json channels(const std::array<double, 3>& v) {
    return {{"Y", v[0]}, {"Cb", v[1]}, {"Cr", v[2]}};
}

// Uploaded bytes of the package's parts, and the zip-compressed file's size (written to a
// temporary file in `scratch`, then removed).
json packageSize(const CompressedBtf& btf, const Scene& scene, const Image& relief,
                 const fs::path& scratch) {
    CompressedBtf direct = btf;  // the direct-mean package: the fit adds one 4 x 1 part
    direct.mean_mode = MeanMode::Direct;
    direct.mean_fit.reset();
    const Package package = packBtf(direct, scene, &relief);
    json parts = json::object();
    size_t total = 0, btf_bytes = 0;
    for (const auto& [name, bytes] : packagePartBytes(package)) {
        parts[name] = bytes;
        total += bytes;
        if (name == "eigen" || name == "weight" || name == "mean") btf_bytes += bytes;
    }
    const fs::path file = scratch / "package.btf.exr";
    writePackage(file, package);
    const auto file_bytes = fs::file_size(file);
    fs::remove(file);
    return {{"bytes", total},
            {"btf_bytes", btf_bytes},
            {"file_bytes", file_bytes},
            {"parts", parts},
            {"slots", package.info.components}};
}

// Thesis fig. 5.4: the mean ABRDF mu (Y) against the fitted Blinn-Phong model, for every
// light of a few views.
json meanCurves(const CompressedBtf& btf) {
    json views = json::array();
    for (const int view : {0, 7, 19}) {  // theta 0, 34 and 51 degrees, phi 0
        json lights = json::array();
        const glm::vec3 v = direction(view).vector();
        for (int light = 0; light < kDirectionCount; ++light) {
            const glm::vec3 l = direction(light).vector();
            const size_t j = size_t(view) * kDirectionCount + size_t(light);
            lights.push_back({{"light", light},
                              {"theta_deg", degrees(direction(light).theta)},
                              {"phi_deg", degrees(direction(light).phi)},
                              {"direct_y", btf.mean[j * 3]},
                              {"fit_y", evalMeanFit(*btf.mean_fit, l, v).x}});
        }
        views.push_back({{"view", view},
                         {"theta_deg", degrees(direction(view).theta)},
                         {"phi_deg", degrees(direction(view).phi)},
                         {"lights", lights}});
    }
    const MeanFit& f = *btf.mean_fit;
    return {{"views", views},
            {"fit",
             {{"ka", {f.ka.x, f.ka.y, f.ka.z}},
              {"kd", {f.kd.x, f.kd.y, f.kd.z}},
              {"ks", {f.ks.x, f.ks.y, f.ks.z}},
              {"shininess", f.shininess}}}};
}

json runJson(const std::array<int, 3>& preset, const Border& border, const CompressStats& s,
             const json& size) {
    json j = {{"components", preset},
              {"border", borderName(border.mode, border.passes)},
              {"image_mse", channels(s.image_mse)},
              {"rgb_mse", s.rgb_mse},
              {"seconds",
               {{"filter", s.seconds_filter},
                {"pca", s.seconds_pca},
                {"fit", s.seconds_fit},
                {"error", s.seconds_error},
                {"total", s.seconds_total}}},
              {"package", size}};
    if (s.rgb_mse_fitted) {
        j["image_mse_fitted_mean"] = channels(*s.image_mse_fitted);
        j["rgb_mse_fitted_mean"] = *s.rgb_mse_fitted;
        j["mean_fit"] = {{"mse", channels(*s.fit_mse)},
                         {"status", s.fit_status},
                         {"evaluations", s.fit_evaluations}};
    }
    return j;
}

void usage() {
    std::fprintf(
        stderr,
        "usage: bench-components [--resolution R] [--spp N] [--height-size N] "
        "[--scenes a,b,...] [--presets Y,CB,CR;...] [--borders MODE,...] "
        "[--border-presets Y,CB,CR;...] [--sweep-scene NAME] [--threads N] [-o FILE.json]\n");
}

struct Options {
    int resolution = 64, spp = 1, height_size = 512, threads = 0;
    std::vector<std::string> scenes = {"stones", "islands", "objects", "text", "anisotropic"};
    std::vector<std::array<int, 3>> presets = {{4, 1, 1},  {8, 2, 2},  {12, 3, 3},
                                               {16, 4, 4}, {20, 8, 8}, {32, 8, 8}};
    std::vector<Border> borders;  // on the sweep scene; the others run border average only
    std::vector<std::array<int, 3>> border_presets;  // empty: every preset
    std::string sweep_scene = "stones", out;
};

// The flags, or nullopt after printing the usage line.
std::optional<Options> parseOptions(int argc, char** argv) {
    Options o;
    std::vector<std::string> border_names = {"none", "black", "average", "impute-2", "impute-3"};
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const bool has_value = i + 1 < argc;
        if (arg == "--resolution" && has_value)
            o.resolution = parseCount(argv[++i], arg, kResolution);
        else if (arg == "--spp" && has_value)
            o.spp = parseCount(argv[++i], arg, kSpp);
        else if (arg == "--height-size" && has_value)
            o.height_size = parseCount(argv[++i], arg, kHeightSize);
        else if (arg == "--threads" && has_value)  // 0: all cores
            o.threads = parseCount(argv[++i], arg, 0, 1024);
        else if (arg == "--scenes" && has_value)
            o.scenes = split(argv[++i], ',');
        else if (arg == "--presets" && has_value) {
            o.presets.clear();
            for (const std::string& p : split(argv[++i], ';'))
                o.presets.push_back(parsePreset(p, arg));
        } else if (arg == "--border-presets" && has_value) {
            for (const std::string& p : split(argv[++i], ';'))
                o.border_presets.push_back(parsePreset(p, arg));
        } else if (arg == "--borders" && has_value)
            border_names = split(argv[++i], ',');
        else if (arg == "--sweep-scene" && has_value)
            o.sweep_scene = argv[++i];
        else if ((arg == "-o" || arg == "--out") && has_value)
            o.out = argv[++i];
        else {
            usage();
            return std::nullopt;
        }
    }
    if (o.scenes.empty() || o.presets.empty())
        throw Error("nothing to measure: no scenes or presets");
    for (const std::string& name : border_names) o.borders.push_back(borderFlag(name));
    return o;
}

// Packages are written here to measure their file size, one at a time.
struct Scratch {
    fs::path path = fs::temp_directory_path() / ("bench-components-" + std::to_string(::getpid()));
    Scratch() { fs::create_directories(path); }
    ~Scratch() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

json settingsJson(const Options& o) {
    return {{"resolution", o.resolution},
            {"spp", o.spp},
            {"height_size", o.height_size},
            {"threads", o.threads},
            {"sweep_scene", o.sweep_scene},
            {"border_presets", o.border_presets.empty() ? o.presets : o.border_presets},
            {"error",
             "MSE over covered pixels of the full reconstruction against the "
             "traced images; linear radiance, unclipped"},
            {"bytes", "package parts as uploaded (32-bit float)"},
            {"file_bytes", "zip-compressed package file, direct mean"}};
}

// Whether the sweep runs `border` at `preset`: average at every preset, the other modes at
// --border-presets only.
bool wanted(const Options& o, const Border& border, const std::array<int, 3>& preset) {
    return border.mode == BorderMode::Average || o.border_presets.empty() ||
           std::find(o.border_presets.begin(), o.border_presets.end(), preset) !=
               o.border_presets.end();
}

// A traced scene and what every compression of it shares.
struct TracedScene {
    std::string name;
    Scene scene;
    RawBtf raw;
    Image relief;
    double trace_seconds = 0.0, relief_seconds = 0.0;
};

TracedScene traceScene(const std::string& name, const Options& o) {
    const std::vector<std::string> overrides = {"btf.resolution=" + std::to_string(o.resolution),
                                                "btf.spp=" + std::to_string(o.spp),
                                                "height.size=" + std::to_string(o.height_size)};
    TracedScene t{name, {}, {}, {}};
    Timer timer;
    t.scene = loadScene(fs::path(BTF_SOURCE_DIR) / "scenes" / (name + ".json"), overrides);
    t.raw = traceBtf(t.scene, {false, {}, nullptr});
    t.trace_seconds = timer.seconds();
    timer.reset();
    t.relief = packageReliefMap(t.scene);
    t.relief_seconds = timer.seconds();
    return t;
}

// One compression of the scene at `preset` and `border`, as its JSON run; the sweep scene's
// runs fit the mean as well. Leaves the compression's statistics in `stats`.
json measureRun(const TracedScene& t, bool sweep, const Border& border,
                const std::array<int, 3>& preset, const fs::path& scratch, CompressStats& stats,
                json& mean_curves) {
    BtfSettings settings = t.scene.btf;
    settings.components = preset;
    settings.border = border.mode;
    settings.impute_passes = border.passes;
    settings.mean = sweep ? MeanMode::Fit : MeanMode::Direct;
    const CompressedBtf btf = compressBtf(t.raw, settings, &stats);
    json run = runJson(preset, border, stats, packageSize(btf, t.scene, t.relief, scratch));
    // fig. 5.4: the mean depends on the border mode, not on the preset
    if (sweep && border.mode == BorderMode::Average && mean_curves.is_null())
        mean_curves = meanCurves(btf);
    std::fprintf(stderr, "%s %d/%d/%d %s: RGB MSE %.5f, PCA %.2f s\n", t.name.c_str(), preset[0],
                 preset[1], preset[2], borderName(border.mode, border.passes).c_str(),
                 stats.rgb_mse, stats.seconds_pca);
    return run;
}

// Every run of one scene: all border modes on the sweep scene, border average elsewhere.
json measureScene(const std::string& name, const Options& o, const fs::path& scratch) {
    const TracedScene t = traceScene(name, o);
    const bool sweep = name == o.sweep_scene;
    json runs = json::array();
    json mean_curves;
    CompressStats stats;
    for (const Border& border : sweep ? o.borders : std::vector<Border>{{BorderMode::Average, 0}})
        for (const auto& preset : o.presets)
            if (wanted(o, border, preset))
                runs.push_back(measureRun(t, sweep, border, preset, scratch, stats, mean_curves));
    json entry = {{"name", name},
                  {"trace_seconds", t.trace_seconds},
                  {"relief_map_seconds", t.relief_seconds},
                  {"covered_fraction", stats.covered_fraction},
                  {"mean_square", channels(stats.image_mean_square)},
                  {"runs", runs}};
    if (!mean_curves.is_null()) entry["mean_curves"] = mean_curves;
    return entry;
}

int run(int argc, char** argv) {
    const std::optional<Options> options = parseOptions(argc, argv);
    if (!options) return 2;
    const Options& o = *options;
    const auto limit = bench::limitThreads(o.threads);
    setLogLevel(LogLevel::Quiet);
    const Scratch scratch;
    json result = {
        {"bench", "components"}, {"settings", settingsJson(o)}, {"scenes", json::array()}};
    for (const std::string& name : o.scenes)
        result["scenes"].push_back(measureScene(name, o, scratch.path));
    bench::writeJson(result, o.out, 1);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return bench::guardedMain("bench-components", run, argc, argv);
}
