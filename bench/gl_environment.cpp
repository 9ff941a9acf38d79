// bench-gl_environment: what the environment light costs at run time (runtime/environment.h).
// Frame times of the BTF renderer (nearest, mean-only, full) and of relief under the
// directional light, under the sky alone and under both, in interleaved rounds (so drift
// does not favour any case); and the refold time when the sky turns (E_i on the CPU plus the
// PCA fold on the GPU, to glFinish).
//
//   bench-gl_environment PACKAGE.btf.exr [--size WxH] [--frames N] [--rounds N]
//                        [--rotations N] [--environment sky|FILE] [--lod L] [-o OUT.json]
#include "bench/bench_util.h"
#include "core/math.h"
#include "core/package.h"
#include "runtime/environment.h"
#include "runtime/gl_context.h"
#include "runtime/headless.h"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace btf {
namespace {

struct Options {
    std::string package;
    int width = 512, height = 512, frames = 10, rounds = 3, rotations = 10;
    std::string environment = "sky";
    float lod = 0.0f;
    std::string output;
};

std::optional<Options> parseOptions(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            std::printf(
                "bench-gl_environment PACKAGE.btf.exr [--size WxH] [--frames N] [--rounds N] "
                "[--rotations N] [--environment sky|FILE] [--lod L] [-o OUT.json]\n");
            return std::nullopt;
        }
        if (arg[0] != '-') {
            o.package = arg;
            continue;
        }
        if (i + 1 >= argc) throw Error(arg + ": needs a value");
        const std::string value = argv[++i];
        if (arg == "--size") {
            const auto x = value.find('x');
            if (x == std::string::npos) throw Error("--size: expected WxH, got '" + value + "'");
            o.width = bench::parseCount(value.substr(0, x), "--size", kImageSide);
            o.height = bench::parseCount(value.substr(x + 1), "--size", kImageSide);
        } else if (arg == "--frames") {
            o.frames = bench::parseCount(value, arg, 1, 10000);
        } else if (arg == "--rounds") {
            o.rounds = bench::parseCount(value, arg, 1, 1000);
        } else if (arg == "--rotations") {
            o.rotations = bench::parseCount(value, arg, 1, 10000);
        } else if (arg == "--environment") {
            o.environment = value;
        } else if (arg == "--lod") {
            o.lod = bench::parseFloat(value, arg);
        } else if (arg == "-o") {
            o.output = value;
        } else {
            throw Error("unknown flag " + arg + " (--help lists them)");
        }
    }
    if (o.package.empty()) throw Error("give PACKAGE.btf.exr (--help)");
    return o;
}

struct Case {
    std::string name;
    RenderSettings settings;
    std::vector<double> median_ms;  // one per round
};

std::vector<Case> makeCases(const Options& o, const std::shared_ptr<const Environment>& sky) {
    std::vector<Case> cases;
    auto add = [&](const std::string& name, RenderMode mode, Interpolation interp, int light) {
        Case c;
        c.name = name;
        c.settings.mode = mode;
        c.settings.interpolation = interp;
        if (mode != RenderMode::Relief) c.settings.lod = o.lod;
        c.settings.light = sphericalDirection(radians(45.0f), radians(200.0f));
        if (light != 0) c.settings.environment = sky;  // 1: sky alone, 2: sky + directional
        c.settings.directional = light != 1;
        cases.push_back(c);
    };
    const char* lights[] = {"directional", "sky", "sky+directional"};
    for (Interpolation interp : {Interpolation::Nearest, Interpolation::Mean, Interpolation::Full})
        for (int light = 0; light < 3; ++light)
            add(std::string("btf ") + toString(interp) + " " + lights[light], RenderMode::Btf,
                interp, light);
    for (int light = 0; light < 2; ++light)
        add(std::string("relief ") + lights[light], RenderMode::Relief, Interpolation::Full, light);
    return cases;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

int run(int argc, char** argv) {
    const std::optional<Options> options = parseOptions(argc, argv);
    if (!options) return 0;
    const Options& o = *options;
    const Package package = readPackage(o.package);
    HeadlessRenderer renderer(package);
    ViewSpec view;
    view.theta = radians(45.0f);
    view.phi = radians(30.0f);
    view.width = o.width;
    view.height = o.height;
    const Camera camera = renderer.camera(view);
    const auto sky = viewEnvironment(o.environment, 40.0f, 200.0f, 3.0f, 0.0f);
    std::vector<Case> cases = makeCases(o, sky);
    for (Case& c : cases) renderer.render(camera, c.settings);  // compile and fold once
    for (int r = 0; r < o.rounds; ++r)
        for (Case& c : cases)
            c.median_ms.push_back(renderer.time(camera, c.settings, o.frames).median_ms);

    // Refold: one frame per rotation of the sky, the fold timed inside the frame.
    std::vector<double> fold_ms;
    RenderSettings turning = cases[2].settings;  // btf nearest, sky alone
    for (int k = 1; k <= o.rotations; ++k) {
        turning.environment = std::make_shared<const Environment>(
            sky->rotated(radians(360.0f * float(k) / float(o.rotations + 1))));
        renderer.render(camera, turning);
        fold_ms.push_back(1e3 * renderer.environment()->foldSeconds());
    }

    nlohmann::json j = {{"package", o.package},         {"renderer", renderer.context().renderer()},
                        {"size", {o.width, o.height}},  {"frames", o.frames},
                        {"rounds", o.rounds},           {"lod", o.lod},
                        {"environment", o.environment}, {"cases", nlohmann::json::array()}};
    std::printf("%-32s %10s\n", "case", "median ms");
    for (const Case& c : cases) {
        const double ms = median(c.median_ms);
        std::printf("%-32s %10.2f\n", c.name.c_str(), ms);
        j["cases"].push_back({{"name", c.name}, {"median_ms", ms}, {"rounds_ms", c.median_ms}});
    }
    const double refold = median(fold_ms);
    std::printf("refold on rotation (median of %d): %.2f ms, folded maps %zu bytes\n", o.rotations,
                refold, renderer.environment()->foldedBytes());
    j["refold"] = {{"median_ms", refold},
                   {"all_ms", fold_ms},
                   {"folded_bytes", renderer.environment()->foldedBytes()}};
    if (!o.output.empty()) bench::writeJson(j, o.output, 2);
    return 0;
}

}  // namespace
}  // namespace btf

int main(int argc, char** argv) {
    return btf::bench::guardedMain("bench-gl_environment", btf::run, argc, argv);
}
