#include "synth/cli.h"

#include "core/atomic_file.h"
#include "core/command_line.h"
#include "core/degrees.h"
#include "core/error.h"
#include "core/log.h"
#include "core/math.h"
#include "core/scene.h"
#include "synth/env_trace.h"
#include "synth/raw_io.h"
#include "synth/stage2.h"
#include "synth/trace.h"

#include <malloc.h>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Arguments {
    std::string scene;
    std::string output;
    std::string raw_out;
    std::string from_raw;
    std::string image;
    std::vector<std::string> sets;
    std::optional<uint64_t> seed;
    int threads = 0;
    std::string stats;
    bool quiet = false;
    bool verbose = false;
};

// "VT,VP:LT,LP" in degrees -> view and light directions in radians.
std::pair<Direction, Direction> parseImagePair(const std::string& text) {
    const std::string usage =
        "--image: expected VT,VP:LT,LP in degrees (e.g. 30,45:60,0), got '" + text + "'";
    const auto colon = text.find(':');
    if (colon == std::string::npos) throw Error(usage);
    auto parseDirection = [&](const std::string& part, const char* what) {
        const auto angles = parseDegreePair(part);
        if (!angles) throw Error(usage);
        const auto [theta, phi] = *angles;
        if (!std::isfinite(theta) || !std::isfinite(phi) || theta < 0.0f || theta > 90.0f)
            throw Error(std::string("--image: ") + what +
                        " theta must be in [0, 90] degrees and phi finite, got '" + part + "'");
        return Direction{radians(theta), radians(wrapDegrees360(phi))};
    };
    return {parseDirection(text.substr(0, colon), "view"),
            parseDirection(text.substr(colon + 1), "light")};
}

uint64_t peakMemoryBytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return uint64_t(usage.ru_maxrss) * 1024;  // Linux reports kilobytes
}

void writeStats(const std::string& path, const json& stats) {
    AtomicFile file(path);
    {
        std::ofstream out(file.tempPath());
        out << stats.dump(2) << "\n";
        if (!out) throw Error("cannot write --stats " + path);
    }
    file.commit();
}

// What the arguments ask for, checked before any work.
struct Plan {
    bool image_mode = false;  // --image: one rectified image
    bool from_raw = false;    // --from-raw: stage 2 only
    bool package = false;     // -o NAME.btf.exr
    std::optional<std::pair<Direction, Direction>> pair;
    bool environment = false;  // --image VT,VP:env: lit by the scene's light.environment
};

Plan planRun(const Arguments& a) {
    Plan plan;
    plan.image_mode = !a.image.empty();
    plan.from_raw = !a.from_raw.empty();
    if (plan.image_mode && (plan.from_raw || !a.raw_out.empty()))
        throw Error(
            "--image renders one image: it cannot be combined with --raw-out or --from-raw");
    if (plan.image_mode && a.output.empty()) throw Error("--image needs -o IMG.exr");
    if (plan.from_raw && !a.raw_out.empty())
        throw Error("--from-raw and --raw-out exclude each other");
    if (plan.from_raw && a.output.empty()) throw Error("--from-raw needs -o NAME.btf.exr");
    if (!plan.image_mode && a.output.empty() && a.raw_out.empty())
        throw Error(
            "nothing to do: give -o NAME.btf.exr, --raw-out RAW.exr or --image VT,VP:LT,LP -o "
            "IMG.exr");
    if (!a.output.empty() && a.output == a.raw_out)
        throw Error("-o and --raw-out name the same file");
    plan.package = !plan.image_mode && !a.output.empty();
    // "VT,VP:env": the view under the scene's environment (synth/env_trace.h)
    plan.environment = plan.image_mode && a.image.size() > 4 &&
                       a.image.compare(a.image.size() - 4, 4, ":env") == 0;
    if (plan.image_mode)
        plan.pair = parseImagePair(plan.environment ? a.image.substr(0, a.image.size() - 3) + "0,0"
                                                    : a.image);
    if (!a.output.empty()) requireOutputFolder(a.output, "-o");
    if (!a.raw_out.empty()) requireOutputFolder(a.raw_out, "--raw-out");
    if (!a.stats.empty()) requireOutputFolder(a.stats, "--stats");
    return plan;
}

Scene loadRunScene(const Arguments& a, json& stats) {
    Timer stage;
    std::vector<std::string> overrides = a.sets;
    if (a.seed) overrides.push_back("btf.seed=" + std::to_string(*a.seed));
    Scene scene = loadScene(a.scene, overrides);
    stats["scene"] = a.scene;
    stats["name"] = scene.name;
    // The arena's width, capped by --threads (global_control does not change the arena).
    stats["threads"] = std::min<size_t>(
        size_t(tbb::this_task_arena::max_concurrency()),
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    stats["settings"] = {{"resolution", scene.btf.resolution},
                         {"spp", scene.btf.spp},
                         {"shadows", scene.shadows},
                         {"bounces", scene.bounces},
                         {"samples", scene.bounce_samples},
                         {"tiled", scene.tiled},
                         {"seed", scene.btf.seed}};
    stats["seconds"]["load"] = stage.seconds();
    logVerbose("btf-synth: loaded " + a.scene + " (" + std::to_string(scene.height.width) + " x " +
               std::to_string(scene.height.height) + " height samples)");
    return scene;
}

RawBtf readRunRaw(const Arguments& a, const Scene& scene, json& stats) {
    stats["mode"] = "from-raw";
    Timer stage;
    RawBtfInfo info;
    RawBtf raw = readRawBtf(a.from_raw, &info);
    stats["seconds"]["read_raw"] = stage.seconds();
    // The package header records the scene's btf.resolution: a raw BTF of another
    // resolution would contradict it.
    if (raw.resolution != scene.btf.resolution)
        throw Error("--from-raw " + a.from_raw + " has resolution " +
                    std::to_string(raw.resolution) + " but the scene asks for " +
                    std::to_string(scene.btf.resolution) +
                    " (use --set btf.resolution=" + std::to_string(raw.resolution) + ")");
    return raw;
}

void recordTrace(const TraceStats& trace_stats, json& stats) {
    const json t = trace_stats.toJson();
    stats["rays"] = t["rays"];
    stats["light_evaluations"] = t["light_evaluations"];
    stats["reflectance_evaluations"] = t["reflectance_evaluations"];
    stats["primary_hits"] = t["primary_hits"];
    stats["seconds"]["setup"] = trace_stats.setup_seconds;
    stats["seconds"]["trace"] = trace_stats.trace_seconds;
    const uint64_t rays =
        trace_stats.primary_rays + trace_stats.shadow_rays + trace_stats.bounce_rays;
    logInfo("btf-synth: traced " + std::to_string(rays) + " rays in " +
            std::to_string(trace_stats.trace_seconds) + " s (" +
            std::to_string(trace_stats.primary_rays) + " primary, " +
            std::to_string(trace_stats.shadow_rays) + " shadow, " +
            std::to_string(trace_stats.bounce_rays) + " bounce)");
}

// Traces the raw BTF, or with --image the one image (written here; the raw BTF stays empty).
RawBtf traceRun(const Arguments& a, const Plan& plan, const Scene& scene, json& stats) {
    RawBtf raw;
    TraceStats trace_stats;
    const Tracer tracer(scene, &trace_stats);
    if (plan.image_mode) {
        stats["mode"] = "image";
        const Image image =
            plan.environment ? renderEnvironmentImage(scene, plan.pair->first, &trace_stats)
                             : tracer.renderImage(plan.pair->first, plan.pair->second, &trace_stats);
        Timer stage;
        writeRadianceImage(a.output, image);
        stats["seconds"]["write_image"] = stage.seconds();
        stats["outputs"].push_back(a.output);
    } else {
        stats["mode"] = plan.package ? "btf" : "raw";
        raw = tracer.traceBtf({logLevel() != LogLevel::Quiet, {}, nullptr}, &trace_stats);
    }
    recordTrace(trace_stats, stats);
    return raw;
}

// --raw-out and the package (stage 2: filter, compress, pack), each written atomically.
// Reconstruction errors are measured only when --stats asks for them (a pass over the raw BTF).
void writeRunOutputs(const Arguments& a, const Plan& plan, const Scene& scene, const RawBtf& raw,
                     json& stats) {
    Timer stage;
    if (!a.raw_out.empty()) {
        writeRawBtf(a.raw_out, raw, {scene.json.dump(), scene.btf.seed});
        stats["seconds"]["write_raw"] = stage.seconds();
        stats["sizes"]["raw_file_bytes"] = fs::file_size(a.raw_out);
        stats["outputs"].push_back(a.raw_out);
        logInfo("btf-synth: wrote " + a.raw_out);
    }
    if (plan.package) {
        stage.reset();
        stats["package"] = runStage2(raw, scene, a.output, Stage2Options{!a.stats.empty()});
        stats["seconds"]["package"] = stage.seconds();
        stats["outputs"].push_back(a.output);
    }
}

void run(const Arguments& a, json& stats) {
    Timer total;
    if (a.quiet && a.verbose) throw Error("-q and -v exclude each other");
    if (a.threads < 0) throw Error("--threads must be >= 1");
    std::unique_ptr<tbb::global_control> thread_limit;
    if (a.threads > 0)
        thread_limit = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(a.threads));
    setLogLevel(a.quiet ? LogLevel::Quiet : a.verbose ? LogLevel::Verbose : LogLevel::Normal);

    const Plan plan = planRun(a);
    const Scene scene = loadRunScene(a, stats);
    const RawBtf raw =
        plan.from_raw ? readRunRaw(a, scene, stats) : traceRun(a, plan, scene, stats);
    // The tracer is gone: hand its freed heap back to the system before stage 2, whose peak it
    // would otherwise raise (glibc keeps freed small blocks in its arenas; bench-stage2 does
    // the same).
    malloc_trim(0);
    if (!plan.image_mode) {
        stats["sizes"]["raw_btf_bytes"] = (raw.rgb.size() + raw.mask.size()) * sizeof(float);
        stats["sizes"]["resolution"] = raw.resolution;
    }
    writeRunOutputs(a, plan, scene, raw, stats);
    if (plan.image_mode) logInfo("btf-synth: wrote " + a.output);
    stats["seconds"]["total"] = total.seconds();
}

}  // namespace

int runSynth(int argc, char** argv) {
    installInterruptCleanup();
    CLI::App app{"btf-synth: synthesize a BTF from a scene file (ray traced with Embree)",
                 "btf-synth"};
    Arguments a;
    app.add_option("scene", a.scene, "scene file (JSON, version 1)")->required();
    app.add_option("-o,--output", a.output, "NAME.btf.exr package, or IMG.exr with --image");
    app.add_option("--raw-out", a.raw_out,
                   "keep the raw BTF in RAW.exr (multi-part EXR, see synth/raw_io.h)");
    app.add_option("--from-raw", a.from_raw,
                   "filter + compress the raw BTF RAW.exr instead of tracing");
    app.add_option("--image", a.image,
                   "render one rectified image for view VT,VP and light LT,LP (degrees), or "
                   "VT,VP:env under the scene's light.environment")
        ->type_name("VT,VP:LT,LP");
    app.add_option("--set", a.sets, "override a scene key, e.g. --set btf.spp=16 (repeatable)")
        ->type_name("KEY=VALUE")
        ->take_all();
    app.add_option("--seed", a.seed, "Monte Carlo seed (overrides btf.seed)");
    app.add_option("--threads", a.threads, "worker threads (default: all cores)");
    app.add_option("--stats", a.stats, "write timings, ray counts, sizes and peak memory as JSON");
    app.add_flag("-q,--quiet", a.quiet, "no progress or messages (errors only)");
    app.add_flag("-v,--verbose", a.verbose, "more messages");
    if (const std::optional<int> stop = parseCommandLine(app, argc, argv, "btf-synth"))
        return *stop;
    json stats = {{"command", "btf-synth"}, {"error", nullptr}};
    int status = 0;
    try {
        run(a, stats);
    } catch (const std::exception& e) {  // btf::Error and anything a library throws
        std::fprintf(stderr, "btf-synth: %s\n", e.what());
        stats["error"] = e.what();
        status = 1;
    }
    stats["peak_memory_bytes"] = peakMemoryBytes();
    if (!a.stats.empty()) {
        try {
            writeStats(a.stats, stats);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "btf-synth: %s\n", e.what());
            status = 1;
        }
    }
    return status;
}

int runSynth(const std::vector<std::string>& args) {
    std::vector<std::string> storage{"btf-synth"};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : storage) argv.push_back(s.data());
    return runSynth(int(argv.size()), argv.data());
}

}  // namespace btf
