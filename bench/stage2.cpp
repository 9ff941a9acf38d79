// Stage 2 (filter + compress + pack, synth/stage2.h) on a traced scene: wall time per step
// and peak memory against the raw BTF's size (the README's Measurements quote both).
//
//   bench-stage2 [SCENE.json] [--set KEY=VALUE ...] [--from-raw RAW.exr] [--raw-out RAW.exr]
//                [-o OUT.btf.exr] [--no-errors]
//   bench-stage2 [SCENE.json] [--set ...] --from-raw RAW.exr --compare [--fit P,S,T,W ...]
//
// Default: scenes/stones.json at its own settings (4 spp; `--set btf.spp=1` for 1 spp), traced
// in-process (the tracer is freed before stage 2, as btf-synth does), package written to a
// temporary file. --from-raw skips the
// tracer, so the peak is stage 2's own (plus reading the raw file).
// --compare runs compressBtf (with its error pass) once per coverage-fit choice on the same raw
// BTF, in one process, and prints their CPU and wall times, products, passes and errors side by
// side: by default the fit before the convergence test (4 passes, each warm pass refined to
// kWarmStartTolerance) and the stage's defaults; each --fit P,S,T,W adds max passes P, warm
// steps per pass S, objective tolerance T (negative: never stop early), warm tolerance W.
#include "synth/stage2.h"
#include "core/error.h"
#include "core/log.h"
#include "core/names.h"
#include "core/scene.h"
#include "core/ycbcr.h"
#include "synth/compress.h"
#include "synth/raw_io.h"
#include "synth/trace.h"

#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

using namespace btf;

namespace {

double peakRssMiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / 1024.0;
}

double currentRssMiB() {
    std::ifstream statm("/proc/self/statm");
    long pages = 0, resident = 0;
    statm >> pages >> resident;
    return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

struct Options {
    std::string scene_file = std::string(BTF_SOURCE_DIR) + "/scenes/stones.json";
    std::vector<std::string> sets;
    std::string from_raw, raw_out, output;
    Stage2Options stage2;
    bool compare = false;
    std::vector<CoverageFit> fits;  // --compare's choices (empty: before and default)
};

// "P,S,T,W" (see --compare above), or nullopt.
std::optional<CoverageFit> parseFit(const std::string& text) {
    CoverageFit fit;
    if (std::sscanf(text.c_str(), "%d,%d,%lf,%lf", &fit.max_passes, &fit.warm_steps, &fit.tolerance,
                    &fit.warm_tolerance) != 4 ||
        fit.max_passes < 1 || fit.warm_steps < 1)
        return std::nullopt;
    return fit;
}

// The flags, or nullopt after printing the usage line.
std::optional<Options> parseOptions(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--set" && i + 1 < argc)
            o.sets.push_back(argv[++i]);
        else if (arg == "--from-raw" && i + 1 < argc)
            o.from_raw = argv[++i];
        else if (arg == "--raw-out" && i + 1 < argc)
            o.raw_out = argv[++i];
        else if (arg == "-o" && i + 1 < argc)
            o.output = argv[++i];
        else if (arg == "--no-errors")
            o.stage2.measure_errors = false;
        else if (arg == "--compare")
            o.compare = true;
        else if (arg == "--fit" && i + 1 < argc && parseFit(argv[i + 1]))
            o.fits.push_back(*parseFit(argv[++i]));
        else if (!arg.empty() && arg[0] != '-')
            o.scene_file = arg;
        else {
            std::fprintf(stderr,
                         "usage: bench-stage2 [SCENE.json] [--set KEY=VALUE ...] "
                         "[--from-raw RAW.exr] [--raw-out RAW.exr] [-o OUT.btf.exr] "
                         "[--no-errors] [--compare [--fit P,S,T,W ...]]\n");
            return std::nullopt;
        }
    }
    return o;
}

void printScene(const Scene& scene) {
    std::printf(
        "scene %s: height %d x %d, R %d, spp %d, components %d/%d/%d, border %s, "
        "mean %s\n",
        scene.name.c_str(), scene.height.width, scene.height.height, scene.btf.resolution,
        scene.btf.spp, scene.btf.components[0], scene.btf.components[1], scene.btf.components[2],
        borderName(scene.btf.border, scene.btf.impute_passes).c_str(), toString(scene.btf.mean));
}

// Traces the scene, frees the tracer and its heap, then runs stage 2 on the raw BTF.
nlohmann::json traceThenStage2(const Scene& scene, const Options& o) {
    RawBtf raw;
    Timer trace_timer;
    {
        const Tracer tracer(scene);
        raw = tracer.traceBtf({false, {}, nullptr});
    }
    std::printf("trace:   %.2f s, RSS now %.0f MiB, peak %.0f MiB\n", trace_timer.seconds(),
                currentRssMiB(), peakRssMiB());
    // Hand the tracer's freed heap back to the system, as btf-synth should before
    // stage 2 (glibc keeps freed small blocks in its arenas otherwise).
    malloc_trim(0);
    std::printf("         after malloc_trim: RSS %.0f MiB\n", currentRssMiB());
    if (!o.raw_out.empty()) writeRawBtf(o.raw_out, raw, {scene.json.dump(), scene.btf.seed});
    return runStage2(raw, scene, o.output, o.stage2);
}

void printStats(const nlohmann::json& stats, const Timer& total) {
    const double raw_mib = stats["raw_bytes"].get<double>() / (1024.0 * 1024.0);
    const auto& s = stats["seconds"];
    std::printf("stage 2: %.2f s (compress %.2f, pack %.2f, write %.2f)\n",
                s["total"].get<double>(), s["compress"].get<double>(), s["pack"].get<double>(),
                s["write"].get<double>());
    if (stats.contains("compress")) {
        const auto& c = stats["compress"];
        std::printf("         filter %.2f s, pca %.2f s, fit %.2f s, error pass %.2f s\n",
                    c["seconds"]["filter"].get<double>(), c["seconds"]["pca"].get<double>(),
                    c["seconds"]["fit"].get<double>(), c["seconds"]["error"].get<double>());
        std::printf("         MSE Y %.6f Cb %.6f Cr %.6f, RGB %.6f\n",
                    c["image_mse"]["Y"].get<double>(), c["image_mse"]["Cb"].get<double>(),
                    c["image_mse"]["Cr"].get<double>(), c["rgb_mse"].get<double>());
    }
    std::printf("total:   %.2f s\n", total.seconds());
    std::printf(
        "memory:  raw BTF %.0f MiB, peak RSS %.0f MiB = %.2fx the raw BTF "
        "(target <= 1.5x)\n",
        raw_mib, peakRssMiB(), peakRssMiB() / raw_mib);
    std::printf("package: %.0f KiB of textures, file %.0f KiB\n",
                stats["texture_bytes"]["total"].get<double>() / 1024.0,
                stats["package_file_bytes"].get<double>() / 1024.0);
    std::printf("stats:   %s\n", stats.dump().c_str());
}

double cpuSeconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// One line per level-channel and one for the whole, for each fit choice.
void printComparison(const std::vector<CoverageFit>& fits, const std::vector<CompressStats>& stats,
                     const std::vector<double>& cpu) {
    for (size_t f = 0; f < fits.size(); ++f) {
        const CoverageFit& fit = fits[f];
        const CompressStats& s = stats[f];
        std::printf(
            "fit %zu: passes <= %d, warm steps <= %d, tolerance %g, warm tolerance %g: "
            "compress %.2f s wall (pca %.2f), %.2f s CPU\n",
            f, fit.max_passes, fit.warm_steps, fit.tolerance, fit.warm_tolerance, s.seconds_total,
            s.seconds_pca, cpu[f]);
        std::printf("  image MSE Y %.7e Cb %.7e Cr %.7e, RGB %.7e\n", s.image_mse[0],
                    s.image_mse[1], s.image_mse[2], s.rgb_mse);
        long products = 0;
        for (const LevelChannelStats& l : s.levels) {
            products += l.products;
            std::printf(
                "  level %d %-2s passes %d products %4ld  %.2f s  weighted %.7e  mse %.7e\n",
                l.level, kChannelNames[l.channel], l.passes, l.products, l.seconds, l.weighted_mse,
                l.mse);
        }
        std::printf("  products %ld\n", products);
    }
    for (size_t f = 1; f < fits.size(); ++f)
        std::printf(
            "fit %zu / fit 0: CPU %.3f, RGB MSE %+.3e relative, Y %+.3e, Cb %+.3e, Cr %+.3e\n", f,
            cpu[f] / cpu[0], stats[f].rgb_mse / stats[0].rgb_mse - 1.0,
            stats[f].image_mse[0] / stats[0].image_mse[0] - 1.0,
            stats[f].image_mse[1] / stats[0].image_mse[1] - 1.0,
            stats[f].image_mse[2] / stats[0].image_mse[2] - 1.0);
}

// --compare: every fit choice on the same raw BTF, one after the other.
void compareFits(const Scene& scene, const Options& o) {
    const RawBtf raw = readRawBtf(o.from_raw);
    std::vector<CoverageFit> fits = o.fits;
    if (fits.empty()) {
        CoverageFit before;
        before.max_passes = kCoverageWeightPasses;
        before.warm_steps = kWarmStartMaxSteps;
        before.tolerance = -1.0;
        before.warm_tolerance = kWarmStartTolerance;
        fits = {before, CoverageFit{}};
    }
    std::vector<CompressStats> stats(fits.size());
    std::vector<double> cpu(fits.size());
    for (size_t f = 0; f < fits.size(); ++f) {
        const double start = cpuSeconds();
        compressBtf(raw, scene.btf, &stats[f], fits[f]);
        cpu[f] = cpuSeconds() - start;
    }
    printComparison(fits, stats, cpu);
}

void measure(const Options& o) {
    Timer total;
    const double rss_start = currentRssMiB();
    const Scene scene = loadScene(o.scene_file, o.sets);
    std::printf("RSS at start %.0f MiB, after loading the scene %.0f MiB\n", rss_start,
                currentRssMiB());
    printScene(scene);
    if (o.compare) {
        if (o.from_raw.empty()) throw Error("--compare needs --from-raw RAW.exr");
        compareFits(scene, o);
        return;
    }
    const nlohmann::json stats = o.from_raw.empty()
                                     ? traceThenStage2(scene, o)
                                     : runStage2FromRaw(o.from_raw, scene, o.output, o.stage2);
    printStats(stats, total);
}

}  // namespace

int main(int argc, char** argv) {
    std::optional<Options> options = parseOptions(argc, argv);
    if (!options) return 2;
    setLogLevel(LogLevel::Quiet);
    // Without -o the package goes to a temporary file, removed whatever happens.
    const bool temporary_output = options->output.empty();
    if (temporary_output)
        options->output = (std::filesystem::temp_directory_path() /
                           ("bench-stage2-" + std::to_string(getpid()) + ".btf.exr"))
                              .string();
    int status = 0;
    try {
        measure(*options);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench-stage2: %s\n", e.what());
        status = 1;
    }
    if (temporary_output) std::filesystem::remove(options->output);
    return status;
}
