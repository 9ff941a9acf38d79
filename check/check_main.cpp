// btf-check: GL relief mapping against the Embree tracer on view/light pairs (check/check.h).
//
//   btf-check SCENE.json -o DIR [--pairs VT,VP:LT,LP;...] [--set KEY=VALUE]... [--size N]
//             [--spp N] [--cone-steps N] [--binary-steps N] [--shadow-steps N]
//             [--object-shadows] [--environment] [--strict] [-q | -v]
//
// On a curved base (torus, sphere) the pairs are orbit view and world light directions and
// the Embree side is the displaced base mesh (check/check.h).
// Writes DIR/check.json and DIR/pair_NN_*.png. Exit status: 0 on success (targets met or
// not, unless --strict), 1 on an error (one line on stderr), 2 for a malformed command line,
// 3 with --strict when the targets are missed.
#include "check/check.h"
#include "core/atomic_file.h"
#include "core/command_line.h"
#include "core/error.h"
#include "core/log.h"
#include "core/scene.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

namespace {

struct Arguments {
    std::string scene;
    std::string output;
    std::string pairs;
    std::vector<std::string> sets;
    int size = 0;
    int spp = 1;
    btf::RenderSettings gl;
    bool object_shadows = false;
    bool environment = false;
    bool strict = false;
    bool quiet = false;
    bool verbose = false;
};

// The pairs to check: --pairs or the base's defaults; under --environment each view once,
// since the sky replaces the pairs' lights.
std::vector<btf::ViewLightPair> checkPairs(const Arguments& a, const btf::Scene& scene,
                                           std::vector<btf::ViewLightPair> pairs) {
    using namespace btf;
    if (pairs.empty())
        pairs = scene.base == BaseShape::Plane ? defaultPairs() : defaultCurvedPairs();
    if (!a.environment) return pairs;
    std::vector<ViewLightPair> views;
    for (const ViewLightPair& p : pairs) {
        const auto same = [&](const ViewLightPair& q) {
            return q.view_theta == p.view_theta && q.view_phi == p.view_phi;
        };
        if (std::none_of(views.begin(), views.end(), same)) views.push_back(p);
    }
    return views;
}

// One line per pair (and its discretization line under --environment), then the summaries.
void report(const Arguments& a, const btf::CheckResult& r) {
    using namespace btf;
    for (const PairResult& p : r.pairs) {
        char line[200];
        const std::string pair = a.environment
                                     ? p.pair.text().substr(0, p.pair.text().find(':')) + ":env"
                                     : p.pair.text();
        std::snprintf(line, sizeof(line), "  %-18s PSNR %7.2f dB  max error %.3g  coverage %.4f%s",
                      pair.c_str(), p.metrics.psnr(), p.metrics.max_error,
                      p.metrics.coverageAgreement(), p.grazing ? "  (grazing)" : "");
        logInfo(line);
        if (p.discretization) {
            std::snprintf(line, sizeof(line),
                          "  %-18s 81 directions vs converged: PSNR %7.2f dB (converged noise "
                          "MSE %.3g)",
                          "", p.discretization->psnr(), p.converged_noise_mse);
            logInfo(line);
        }
    }
    auto summary = [](const char* what, const CheckSummary& s) {
        char line[200];
        std::snprintf(line, sizeof(line),
                      "btf-check: %s (%d pairs): median PSNR %.2f dB, min coverage agreement %.4f",
                      what, s.pairs, s.median_psnr, s.min_coverage_agreement);
        logInfo(line);
    };
    summary("away from grazing", r.away_from_grazing);
    summary("all", r.all);
    logInfo(std::string("btf-check: targets (median PSNR >= 40 dB, coverage >= 99.5% away from "
                        "grazing) ") +
            (r.away_from_grazing.meets_target ? "met" : "MISSED") + "; wrote " + a.output +
            "/check.json");
}

int run(const Arguments& a) {
    using namespace btf;
    if (a.quiet && a.verbose) throw Error("-q and -v exclude each other");
    setLogLevel(a.quiet ? LogLevel::Quiet : a.verbose ? LogLevel::Verbose : LogLevel::Normal);
    // Malformed pairs fail before the scene is built.
    std::vector<ViewLightPair> pairs =
        a.pairs.empty() ? std::vector<ViewLightPair>{} : parsePairs(a.pairs);
    // Shadows on unless the user's --set turns them off (theirs come later and win).
    std::vector<std::string> overrides{"shadows=true"};
    overrides.insert(overrides.end(), a.sets.begin(), a.sets.end());
    const Scene scene = loadScene(a.scene, overrides);
    pairs = checkPairs(a, scene, std::move(pairs));
    if (a.object_shadows && scene.base == BaseShape::Plane)
        throw Error("--object-shadows: only for curved bases (torus, sphere)");

    CheckOptions options;
    options.size = a.size;
    options.spp = a.spp;
    options.gl = a.gl;
    options.output_dir = a.output;
    options.progress = logLevel() != LogLevel::Quiet;
    options.overrides = a.sets;
    options.scene_file = a.scene;
    options.shadow_reach = a.object_shadows ? ShadowReach::Object : ShadowReach::Volume;
    options.environment = a.environment;
    const CheckResult r = runCheck(scene, pairs, options);
    report(a, r);
    return a.strict && !r.away_from_grazing.meets_target ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    btf::installInterruptCleanup();
    CLI::App app{"btf-check: GL relief mapping against Embree on view/light pairs", "btf-check"};
    Arguments a;
    app.add_option("scene", a.scene, "scene file (JSON, version 1)")->required();
    app.add_option("-o,--output", a.output, "output folder (created): check.json + PNGs")
        ->required();
    app.add_option("--pairs", a.pairs,
                   "view/light pairs in degrees, ';'-separated (default: 18 over the 81 x 81 set; "
                   "curved bases: 8 orbit views and world lights)")
        ->type_name("VT,VP:LT,LP;...");
    app.add_option("--set", a.sets, "override a scene key, e.g. --set height.size=128 (repeatable)")
        ->type_name("KEY=VALUE")
        ->take_all();
    app.add_option("--size", a.size,
                   "image side in pixels (default: the scene's btf.resolution; curved bases 128)");
    app.add_option("--spp", a.spp,
                   "samples per pixel, a square k x k: both sides render at k x size and average k "
                   "x k blocks (default 1: the pixel centre)");
    app.add_option("--cone-steps", a.gl.cone_steps, "GL relaxed cone steps per primary ray")
        ->capture_default_str();
    app.add_option("--binary-steps", a.gl.binary_steps, "GL binary search steps")
        ->capture_default_str();
    app.add_option("--shadow-steps", a.gl.shadow_steps, "GL cone steps per shadow ray")
        ->capture_default_str();
    app.add_flag("--object-shadows", a.object_shadows,
                 "curved bases: let the whole object shadow in the Embree image (default: the "
                 "relief volume only, as the GL renderer)");
    app.add_flag("--environment", a.environment,
                 "light by the scene's light.environment (the pairs' lights are ignored): GL "
                 "relief vs Embree on the 81 directions, and those vs Embree converged");
    app.add_flag("--strict", a.strict, "exit 3 when the targets are missed");
    app.add_flag("-q,--quiet", a.quiet, "no progress or messages (errors only)");
    app.add_flag("-v,--verbose", a.verbose, "more messages");
    if (const std::optional<int> stop = btf::parseCommandLine(app, argc, argv, "btf-check"))
        return *stop;
    try {
        return run(a);
    } catch (const std::exception& e) {  // btf::Error and anything a library throws
        std::fprintf(stderr, "btf-check: %s\n", e.what());
        return 1;
    }
}
