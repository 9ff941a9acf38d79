#include "synth/cli.h"

#include "core/atomic_file.h"
#include "core/command_line.h"
#include "core/degrees.h"
#include "core/error.h"
#include "core/log.h"
#include "core/math.h"
#include "core/package.h"
#include "core/scene.h"
#include "synth/batch.h"
#include "synth/content_hash.h"
#include "synth/env_trace.h"
#include "synth/estimate.h"
#include "synth/file_io.h"
#include "synth/import.h"
#include "synth/memory_model.h"
#include "synth/merge.h"
#include "synth/process_memory.h"
#include "synth/raw_io.h"
#include "synth/stage2.h"
#include "synth/task.h"
#include "synth/trace.h"

#include <malloc.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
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

using Arguments = SynthArguments;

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

void writeStats(const std::string& path, const json& stats) {
    AtomicFile file(path);
    {
        std::ofstream out(file.tempPath());
        out << stats.dump(2) << "\n";
        out.close();  // a full disk may show only when the last buffer is flushed
        if (!out) throw Error("cannot write --stats " + path);
    }
    file.commit();
}

// What the arguments ask for, checked before any work.
struct Plan {
    bool image_mode = false;   // --image: one rectified image
    bool from_raw = false;     // --from-raw: stage 2 only
    bool from_images = false;  // --from-images: a measured image set, then stage 2
    bool package = false;      // -o NAME.btf.exr
    std::optional<std::pair<Direction, Direction>> pair;
    std::optional<Share> slice;  // --views I/N: that slice into a partial raw BTF
    bool merge = false;          // btf-synth merge: the parts instead of tracing
    bool environment = false;    // --image VT,VP:env: lit by the scene's light.environment
};

// --views (stage 1 only, into --raw-out) and merge (parts instead of tracing).
void planShares(const Arguments& a, Plan& plan) {
    plan.merge = !a.parts.empty();
    if (!a.views.empty()) {
        if (plan.image_mode || plan.from_raw || plan.package || a.raw_out.empty())
            throw Error(
                "--views I/N traces a slice of the views: it needs --raw-out PART.exr and "
                "excludes -o, --image and --from-raw");
        plan.slice = parseShare(a.views, "--views", kDirectionCount);
    }
    if (plan.merge && (plan.image_mode || plan.from_raw || !plan.package))
        throw Error("merge needs -o NAME.btf.exr and excludes --image and --from-raw");
}

// --from-images replaces the scene and the tracing; --height needs it.
void planImport(const Arguments& a, Plan& plan) {
    plan.from_images = !a.from_images.empty();
    if (!a.height.empty() && !plan.from_images) throw Error("--height needs --from-images PATH");
    if (!plan.from_images) return;
    if (!a.scene.empty())
        throw Error("--from-images builds its own scene: give no SCENE.json (--set still applies)");
    if (a.output.empty()) throw Error("--from-images needs -o NAME.btf.exr");
    if (!a.image.empty() || !a.from_raw.empty() || !a.views.empty() || a.dry_run)
        throw Error("--from-images excludes --image, --from-raw, --views and --dry-run");
}

Plan planRun(const Arguments& a) {
    Plan plan;
    planImport(a, plan);
    if (plan.from_images) {
        plan.package = true;
        requireOutputFolder(a.output, "-o");
        if (!a.raw_out.empty()) requireOutputFolder(a.raw_out, "--raw-out");
        if (!a.stats.empty()) requireOutputFolder(a.stats, "--stats");
        return plan;
    }
    if (a.scene.empty()) throw Error("a SCENE.json is required (or --from-images PATH)");
    plan.image_mode = !a.image.empty();
    plan.from_raw = !a.from_raw.empty();
    if (plan.image_mode && (plan.from_raw || !a.raw_out.empty()))
        throw Error(
            "--image renders one image: it cannot be combined with --raw-out or --from-raw");
    if (plan.image_mode && a.output.empty()) throw Error("--image needs -o IMG.exr");
    if (plan.from_raw && !a.raw_out.empty())
        throw Error("--from-raw and --raw-out exclude each other");
    if (plan.from_raw && a.output.empty()) throw Error("--from-raw needs -o NAME.btf.exr");
    if (!plan.image_mode && !a.dry_run && a.output.empty() && a.raw_out.empty())
        throw Error(
            "nothing to do: give -o NAME.btf.exr, --raw-out RAW.exr or --image VT,VP:LT,LP -o "
            "IMG.exr");
    if (!a.output.empty() && a.output == a.raw_out)
        throw Error("-o and --raw-out name the same file");
    plan.package = !plan.image_mode && !a.output.empty();
    planShares(a, plan);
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
    if (raw.directions != scene.btf.directions)
        throw Error("--from-raw " + a.from_raw + " has direction set " + raw.directions.name() +
                    " but the scene asks for " + scene.btf.directions.name() +
                    " (use --set btf.directions=" + raw.directions.name() + ")");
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
            plan.environment
                ? renderEnvironmentImage(scene, plan.pair->first, &trace_stats)
                : tracer.renderImage(plan.pair->first, plan.pair->second, &trace_stats);
        Timer stage;
        writeRadianceImage(a.output, image);
        stats["seconds"]["write_image"] = stage.seconds();
        stats["outputs"].push_back(a.output);
    } else {
        stats["mode"] = plan.package ? "btf" : "raw";
        TraceOptions options{logLevel() != LogLevel::Quiet, {}, nullptr};
        if (plan.slice) {
            stats["mode"] = "slice";
            stats["slice"] = a.views;
            options.views = sliceViews(*plan.slice, scene.btf.directions.count());
        }
        raw = tracer.traceBtf(options, &trace_stats);
    }
    recordTrace(trace_stats, stats);
    return raw;
}

// Stage 2 with the content hash in the package header, written once, atomically. The raw BTF
// is its last use: without --stats's error pass, stage 2 takes its memory over.
json stampedStage2(RawBtf& raw, const Scene& scene, const std::string& target,
                   const std::string& hash, Stage2Options options) {
    options.content_hash = hash;
    json stats = runStage2Consuming(raw, scene, target, options);
    logInfo("btf-synth: wrote " + target);
    return stats;
}

// btf-synth merge: the parts, checked and combined (synth/merge.h).
RawBtf mergeRun(const Arguments& a, const Scene& scene, json& stats) {
    stats["mode"] = "merge";
    Timer stage;
    std::vector<fs::path> parts(a.parts.begin(), a.parts.end());
    RawBtf raw =
        mergeRawParts(parts, stats["content_hash"], scene.btf.resolution, scene.btf.directions);
    stats["seconds"]["read_parts"] = stage.seconds();
    logInfo("btf-synth: merged " + std::to_string(parts.size()) + " parts");
    return raw;
}

// Whether the run reads or writes a file through btf-synth's file I/O module: the raw BTF,
// an imported image set, --image's picture (a scene's texture or environment file, read as
// the scene loads, besides).
bool usesFileIo(const Arguments& a, const Plan& plan) {
    return plan.from_images || plan.from_raw || plan.merge || plan.image_mode || !a.raw_out.empty();
}

// --dry-run prints the estimate (stdout, one JSON object); the memory check refuses a run
// whose estimated peak exceeds --max-memory or, without it, the memory available.
// Returns whether to stop (a dry run).
bool checkBeforeWork(const Arguments& a, const Plan& plan, const Scene& scene, json& stats) {
    if (plan.image_mode && !a.dry_run) return false;
    const uint64_t limit =
        a.max_memory.empty() ? availableMemoryBytes() : parseBytes(a.max_memory, "--max-memory");
    const char* where = a.max_memory.empty() ? "the memory available" : "--max-memory";
    if (a.dry_run) {
        const RunEstimate estimate = estimateRun(scene, usesFileIo(a, plan));
        json out = estimate.toJson();
        out["scene"] = a.scene;
        out["content_hash"] = stats["content_hash"];
        out["memory_limit_bytes"] = limit;
        out["fits"] = limit == 0 || estimate.peak_memory_bytes <= limit;
        stats["estimate"] = out;
        std::printf("%s\n", out.dump().c_str());
        std::fflush(stdout);
        requireMemory(estimate.peak_memory_bytes, limit, where);
        return true;
    }
    const uint64_t needed = estimatePeakMemory(scene, !a.stats.empty(), usesFileIo(a, plan));
    stats["estimated_peak_memory_bytes"] = needed;
    requireMemory(needed, limit, where);
    return false;
}

// --raw-out and the package (stage 2: filter, compress, pack), each written atomically.
// Reconstruction errors are measured only when --stats asks for them (a pass over the raw BTF);
// without them the package consumes the raw BTF (written first with --raw-out).
void writeRunOutputs(const Arguments& a, const Plan& plan, const Scene& scene, RawBtf& raw,
                     json& stats) {
    Timer stage;
    const std::string hash = stats["content_hash"];
    if (!a.raw_out.empty()) {
        const RawBtfInfo info{scene.json.dump(), scene.btf.seed};
        if (plan.slice)
            writeRawPart(a.raw_out, raw,
                         {info, hash, plan.slice->index, plan.slice->count,
                          sliceViews(*plan.slice, scene.btf.directions.count()), raw.resolution});
        else
            writeRawBtf(a.raw_out, raw, info);
        stats["seconds"]["write_raw"] = stage.seconds();
        stats["sizes"]["raw_file_bytes"] = fs::file_size(a.raw_out);
        stats["outputs"].push_back(a.raw_out);
        logInfo("btf-synth: wrote " + a.raw_out);
    }
    if (plan.package) {
        stage.reset();
        stats["package"] =
            stampedStage2(raw, scene, a.output, hash, Stage2Options{!a.stats.empty(), {}});
        stats["seconds"]["package"] = stage.seconds();
        stats["outputs"].push_back(a.output);
    }
}

// The process-wide settings of a command: threads, log level and format.
struct ProcessSettings {
    std::unique_ptr<tbb::global_control> thread_limit;
};

void applyProcessSettings(const Arguments& a, ProcessSettings& settings) {
    if (a.quiet && a.verbose) throw Error("-q and -v exclude each other");
    if (a.threads < 0) throw Error("--threads must be >= 1");
    if (a.log_format != "text" && a.log_format != "json")
        throw Error("--log-format is '" + a.log_format + "', expected text or json");
    if (a.threads > 0)
        settings.thread_limit = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(a.threads));
    setLogLevel(a.quiet ? LogLevel::Quiet : a.verbose ? LogLevel::Verbose : LogLevel::Normal);
    setLogFormat(a.log_format == "json" ? LogFormat::Json : LogFormat::Text);
}

// The scene of an imported image set: a plane of the images' resolution and direction set
// (flat: depth 0), or the --height map's surface at the scene default depth; then --set.
Scene importedScene(const Arguments& a, const RawBtf& raw) {
    json doc = {{"version", 1},
                {"name", fs::path(a.output).stem().stem().string()},
                {"depth", a.height.empty() ? 0.0 : 0.1},
                {"btf", {{"resolution", raw.resolution}}}};
    doc["height"] = a.height.empty() ? json{{"generator", "plane"}, {"size", 2}}
                                     : json{{"file", fs::absolute(a.height).string()}};
    const auto& known = DirectionSet::knownNames();
    if (std::find(known.begin(), known.end(), raw.directions.name()) != known.end())
        doc["btf"]["directions"] = raw.directions.name();
    Scene scene = sceneFromJson(doc, fs::current_path(), a.sets);
    if (scene.btf.resolution != raw.resolution)
        throw Error("--from-images: the images are " + std::to_string(raw.resolution) +
                    " pixels wide; btf.resolution cannot change that");
    scene.btf.directions = raw.directions;
    scene.surface = !a.height.empty();
    return scene;
}

void runImport(const Arguments& a, const Plan& plan, json& stats) {
    Timer total, stage;
    stats["mode"] = "from-images";
    RawBtf raw = importImageSet(a.from_images);
    stats["seconds"]["read_images"] = stage.seconds();
    const Scene scene = importedScene(a, raw);
    logInfo("btf-synth: read " + std::to_string(raw.count() * raw.count()) + " images of " +
            std::to_string(raw.resolution) + " x " + std::to_string(raw.resolution) +
            " pixels, direction set " + raw.directions.name());
    stats["content_hash"] = contentHash(scene);
    stats["sizes"]["raw_btf_bytes"] = (raw.rgb.size() + raw.mask.size()) * sizeof(float);
    stats["sizes"]["resolution"] = raw.resolution;
    writeRunOutputs(a, plan, scene, raw, stats);
    stats["seconds"]["total"] = total.seconds();
}

void run(const Arguments& a, json& stats) {
    Timer total;
    const Plan plan = planRun(a);
    // A missing or broken file I/O module stops here, not after the trace; loaded now where
    // the run reads or writes through it (synth/file_io.h). The package run never loads it.
    requireFileIo(usesFileIo(a, plan));
    if (plan.from_images) return runImport(a, plan, stats);
    const Scene scene = loadRunScene(a, stats);
    stats["content_hash"] = contentHash(scene);
    if (checkBeforeWork(a, plan, scene, stats)) return;
    RawBtf raw = plan.merge      ? mergeRun(a, scene, stats)
                 : plan.from_raw ? readRunRaw(a, scene, stats)
                                 : traceRun(a, plan, scene, stats);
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

// The options every scene command shares (btf-synth SCENE, merge).
void addSceneOptions(CLI::App& app, Arguments& a) {
    app.add_option("--set", a.sets, "override a scene key, e.g. --set btf.spp=16 (repeatable)")
        ->type_name("KEY=VALUE")
        ->take_all();
    app.add_option("--seed", a.seed, "Monte Carlo seed (overrides btf.seed)");
    app.add_option("--threads", a.threads, "worker threads (default: all cores)");
    app.add_option("--stats", a.stats, "write timings, ray counts, sizes and peak memory as JSON");
    app.add_option("--max-memory", a.max_memory,
                   "refuse to start when the estimated peak exceeds this (4G, 512M; default: the "
                   "memory available)");
    app.add_option("--log-format", a.log_format, "text (default) or json: one object per line");
    app.add_flag("-q,--quiet", a.quiet, "no progress or messages (errors only)");
    app.add_flag("-v,--verbose", a.verbose, "more messages");
}

// Parsed arguments -> the run, its error line and --stats.
int execute(const Arguments& a) {
    json stats;
    ProcessSettings settings;
    try {
        applyProcessSettings(a, settings);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "btf-synth: %s\n", e.what());
        stats = {{"command", "btf-synth"}, {"error", e.what()}};
        try {
            if (!a.stats.empty()) writeStats(a.stats, stats);
        } catch (const std::exception& write_error) {
            std::fprintf(stderr, "btf-synth: %s\n", write_error.what());
        }
        return 1;
    }
    stats = runScene(a);
    int status = stats["error"].is_null() ? 0 : 1;
    if (status) logError("btf-synth: " + stats["error"].get<std::string>());
    if (stats.contains("stats_error")) {
        logError("btf-synth: " + stats["stats_error"].get<std::string>());
        status = 1;
    }
    return status;
}

int runMerge(int argc, char** argv) {
    CLI::App app{
        "btf-synth merge: combine the partial raw BTFs of one scene (--views I/N) and "
        "run stage 2",
        "btf-synth merge"};
    Arguments a;
    app.add_option("scene", a.scene, "scene file (JSON, version 1)")->required();
    app.add_option("parts", a.parts, "the partial raw BTFs, together every view once")->required();
    app.add_option("-o,--output", a.output, "NAME.btf.exr package")->required();
    app.add_option("--raw-out", a.raw_out, "also keep the merged raw BTF");
    addSceneOptions(app, a);
    if (const std::optional<int> stop = parseCommandLine(app, argc, argv, "btf-synth merge"))
        return *stop;
    return execute(a);
}

}  // namespace

nlohmann::json runScene(const SynthArguments& a) {
    json stats = {{"command", "btf-synth"}, {"error", nullptr}};
    try {
        run(a, stats);
    } catch (const std::exception& e) {  // btf::Error and anything a library throws
        stats["error"] = e.what();
    }
    stats["peak_memory_bytes"] = peakResidentBytes();
    if (!a.stats.empty()) {
        try {
            writeStats(a.stats, stats);
        } catch (const std::exception& e) {
            stats["stats_error"] = e.what();
        }
    }
    return stats;
}

int runSynth(int argc, char** argv) {
    installInterruptCleanup();
    if (argc > 1 && std::string(argv[1]) == "batch") return runBatch(argc - 1, argv + 1);
    if (argc > 1 && std::string(argv[1]) == "merge") return runMerge(argc - 1, argv + 1);
    CLI::App app{
        "btf-synth: synthesize a BTF from a scene file (ray traced with Embree); "
        "btf-synth batch / merge --help for the batch commands",
        "btf-synth"};
    Arguments a;
    app.add_option("scene", a.scene, "scene file (JSON, version 1); none with --from-images");
    app.add_option("-o,--output", a.output, "NAME.btf.exr package, or IMG.exr with --image");
    app.add_option("--from-images", a.from_images,
                   "a measured image set (UBO2003/ATRIUM zip or folder of JPEGs, UTIA folder of "
                   "PNG/EXR) instead of a scene")
        ->type_name("PATH");
    app.add_option("--height", a.height, "with --from-images: the surface's height map")
        ->type_name("FILE");
    app.add_option("--raw-out", a.raw_out,
                   "keep the raw BTF in RAW.exr (multi-part EXR, see synth/raw_io.h)");
    app.add_option("--from-raw", a.from_raw,
                   "filter + compress the raw BTF RAW.exr instead of tracing");
    app.add_option("--image", a.image,
                   "render one rectified image for view VT,VP and light LT,LP (degrees), or "
                   "VT,VP:env under the scene's light.environment")
        ->type_name("VT,VP:LT,LP");
    app.add_option("--views", a.views,
                   "trace slice I of N of the 81 views (I, I+N, ...) into --raw-out PART.exr")
        ->type_name("I/N");
    app.add_flag("--dry-run", a.dry_run,
                 "print the estimate (rays, seconds, peak memory, output bytes) and stop");
    addSceneOptions(app, a);
    if (const std::optional<int> stop = parseCommandLine(app, argc, argv, "btf-synth"))
        return *stop;
    if (a.scene.empty() && a.from_images.empty()) {
        std::fprintf(stderr, "btf-synth: scene is required (or --from-images PATH)\n");
        return 2;
    }
    return execute(a);
}

int runSynth(const std::vector<std::string>& args) {
    std::vector<std::string> storage{"btf-synth"};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : storage) argv.push_back(s.data());
    return runSynth(int(argv.size()), argv.data());
}

}  // namespace btf
