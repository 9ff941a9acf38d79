// Filtering correctness (thesis 5.1, figs. 5.1 and 5.2): the scene rendered small
// (lod 1..4, N = R / 2^lod pixels across, rectified framing) by the Embree tracer with many
// samples per pixel (the truth), the BTF renderer, and the relief renderer with and without
// mipmapped textures; each one's RGB MSE against the truth (bench/eval/filtering.h says exactly
// what is compared and why that is fair), and where the BTF's error comes from (the
// uncompressed pyramid level; the package's CPU reconstruction). Prints a Markdown table
// per lod and the target (BTF error <= 1/3 of mipmapped relief's at lod >= 2), writes
// DIR/filtering.json and one PNG strip per pair.
//
//   bench-gl_filtering SCENE.json -o DIR [--package P.btf.exr] [--set KEY=VALUE]...
//       [--lods 1,2,3,4] [--pairs "VT,VP:LT,LP;..."] [--truth-scale 4] [--truth-spp 16]
//       [--interp full] [--panel 128] [--threads N] [-q]
//
// Without --package the scene is synthesized in-process (btf-synth's pipeline: trace,
// filter, compress) into DIR/NAME.btf.exr first; a given package must be the scene's (with
// the same --set). Exit 0 on success (whether or not the target is met: the JSON says), 1
// with one line on stderr on failure.
#include "bench/bench_util.h"
#include "bench/eval/filtering.h"
#include "core/error.h"
#include "core/log.h"
#include "core/package.h"
#include "core/scene.h"
#include "synth/stage2.h"
#include "synth/trace.h"

#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

using namespace btf;

namespace {

std::vector<int> parseLods(const std::string& text) {
    std::vector<int> lods;
    for (const std::string& item : bench::split(text, ','))
        lods.push_back(bench::parseCount(item, "--lods", 0, 16));
    if (lods.empty()) throw Error("--lods: empty list");
    return lods;
}

// The counts this program takes: positive, below any size that could fit in memory.
int parseInt(const std::string& text, const std::string& flag) {
    return bench::parseCount(text, flag, 1, 1 << 20);
}

struct Arguments {
    std::string scene_file, package_file, output, lods = "1,2,3,4", pairs, interp = "full";
    std::vector<std::string> overrides;
    FilteringOptions options;
    int threads = 0;
    bool quiet = false;
};

Arguments parseArguments(int argc, char** argv) {
    Arguments a;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw Error(arg + " needs a value");
            return argv[++i];
        };
        if (arg == "-o")
            a.output = value();
        else if (arg == "--package")
            a.package_file = value();
        else if (arg == "--set")
            a.overrides.push_back(value());
        else if (arg == "--lods")
            a.lods = value();
        else if (arg == "--pairs")
            a.pairs = value();
        else if (arg == "--truth-scale")
            a.options.truth_scale = parseInt(value(), "--truth-scale");
        else if (arg == "--truth-spp")
            a.options.truth_spp = parseInt(value(), "--truth-spp");
        else if (arg == "--interp")
            a.interp = value();
        else if (arg == "--panel")
            a.options.panel_size = parseInt(value(), "--panel");
        else if (arg == "--threads")
            a.threads = parseInt(value(), "--threads");
        else if (arg == "-q")
            a.quiet = true;
        else if (!arg.empty() && arg[0] != '-' && a.scene_file.empty())
            a.scene_file = arg;
        else
            throw Error("unknown argument '" + arg +
                        "' (usage: bench-gl_filtering SCENE.json -o DIR [--package P] [--set "
                        "K=V] [--lods L,..] [--pairs P;..] [--truth-scale S] [--truth-spp N] "
                        "[--interp I] [--panel PX] [--threads N] [-q])");
    }
    if (a.scene_file.empty()) throw Error("no scene file given");
    if (a.output.empty()) throw Error("-o DIR is required");
    return a;
}

// btf-synth's pipeline in-process (trace, filter, compress) into DIR/NAME.btf.exr.
std::string synthesize(const Scene& scene, const std::string& output, bool quiet) {
    std::filesystem::create_directories(output);
    const std::string package_file =
        (std::filesystem::path(output) / (scene.name + ".btf.exr")).string();
    TraceOptions trace_options;
    trace_options.progress = !quiet;
    const RawBtf raw = traceBtf(scene, trace_options);
    Stage2Options stage2;
    stage2.measure_errors = false;
    runStage2(raw, scene, package_file, stage2);
    return package_file;
}

void printTable(const Scene& scene, const Package& package, const Arguments& a,
                const FilteringResult& result, double synth_seconds, double seconds) {
    const FilteringOptions& options = a.options;
    std::printf(
        "Filtering, %s: R = %d, truth %dx%d px x %d spp, %zu pairs, BTF "
        "interp %s\n\n",
        scene.name.c_str(), package.info.resolution, package.info.resolution * options.truth_scale,
        package.info.resolution * options.truth_scale, options.truth_spp, result.pairs.size(),
        a.interp.c_str());
    std::printf(
        "| lod | N | (b) BTF | (c) relief mipmap | (d) relief none | (b)/(c) | uncompressed "
        "pyramid | package, set pairs | (b), set pairs |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (const FilteringSummary& s : result.lods)
        std::printf("| %d | %d | %.3e | %.3e | %.3e | %.3f | %.3e | %.3e | %.3e |\n", s.lod, s.size,
                    s.mean_mse[size_t(FilterMethod::Btf)],
                    s.mean_mse[size_t(FilterMethod::ReliefMipmap)],
                    s.mean_mse[size_t(FilterMethod::ReliefNone)], s.btf_to_mipmap,
                    s.mean_pyramid_mse, s.mean_package_mse, s.mean_btf_mse_in_set);
    std::printf(
        "\nTarget (b) <= %.3f (c) at lod >= %d: %s. Synthesis %.1f s, "
        "comparison %.1f s.\n",
        kTargetBtfToMipmapRatio, kTargetMinLod, result.target_met ? "met" : "NOT met",
        synth_seconds, seconds);
}

int run(int argc, char** argv) {
    Arguments a = parseArguments(argc, argv);
    if (a.quiet) setLogLevel(LogLevel::Quiet);
    const auto limit = bench::limitThreads(a.threads);

    const Scene scene = loadScene(a.scene_file, a.overrides);
    FilteringOptions& options = a.options;
    options.lods = parseLods(a.lods);
    if (!a.pairs.empty()) options.pairs = parsePairs(a.pairs);
    options.interpolation = parseInterpolation(a.interp);
    options.output_dir = a.output;
    options.progress = !a.quiet;
    options.scene_file = a.scene_file;
    options.overrides = a.overrides;

    Timer synth_timer;
    double synth_seconds = 0;
    if (a.package_file.empty()) {
        a.package_file = synthesize(scene, a.output, a.quiet);
        synth_seconds = synth_timer.seconds();
    }
    options.package_file = a.package_file;
    const Package package = readPackage(a.package_file);

    Timer timer;
    const FilteringResult result = runFiltering(scene, package, options);
    printTable(scene, package, a, result, synth_seconds, timer.seconds());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return bench::guardedMain("bench-gl_filtering", run, argc, argv);
}
