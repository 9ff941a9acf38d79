#include "synth/batch.h"

#include "core/atomic_file.h"
#include "core/command_line.h"
#include "core/error.h"
#include "core/log.h"
#include "core/package.h"
#include "core/scene.h"
#include "synth/cli.h"
#include "synth/content_hash.h"
#include "synth/file_io.h"
#include "synth/raw_io.h"
#include "synth/task.h"

#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <thread>

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct BatchArguments {
    std::vector<std::string> scenes;
    std::string list;
    std::string output;
    int jobs = 1;
    int split = 0;  // 0: whole scenes
    std::string task;
    SynthArguments scene;  // --set, --seed, --threads, --max-memory, --dry-run, log flags
};

// One thing to do: a whole scene (slice < 0) or one slice of it.
struct Item {
    size_t scene = 0;
    int slice = -1;
};

struct Result {
    std::string status = "failed";  // done | skipped | failed
    std::string error;
    double seconds = 0;
    double rays = 0;
    double package_bytes = 0;
    std::string note;  // why it was redone, or what was skipped
};

struct Batch {
    BatchArguments args;
    fs::path dir;
    std::vector<std::string> files;  // scene files
    std::vector<std::string> names;  // their stems
    std::optional<Share> task;
    int threads_per_job = 1;
};

// Scene files from the command line and --list (one per line; blank lines and lines starting
// with # skipped; paths as written, relative to the current folder).
std::vector<std::string> sceneFiles(const BatchArguments& a) {
    std::vector<std::string> files = a.scenes;
    if (!a.list.empty()) {
        std::ifstream in(a.list);
        if (!in) throw Error("--list " + a.list + ": cannot read");
        std::string line;
        while (std::getline(in, line)) {
            const size_t first = line.find_first_not_of(" \t\r");
            if (first == std::string::npos || line[first] == '#') continue;
            const size_t last = line.find_last_not_of(" \t\r");
            files.push_back(line.substr(first, last - first + 1));
        }
    }
    if (files.empty()) throw Error("no scenes: give SCENE.json... or --list FILE");
    return files;
}

// --threads, else the CPUs the scheduler gave this job (SLURM_CPUS_PER_TASK, then the first
// count of SLURM_JOB_CPUS_PER_NODE, "2" or "2(x3)"), else every core: a task that used every
// core of a node shared with other tasks would only slow them all down.
int batchThreads(int requested) {
    if (requested > 0) return requested;
    for (const char* name : {"SLURM_CPUS_PER_TASK", "SLURM_JOB_CPUS_PER_NODE"}) {
        const char* value = std::getenv(name);
        const int n = value ? std::atoi(value) : 0;
        if (n > 0) return n;
    }
    return int(tbb::info::default_concurrency());
}

Batch planBatch(const BatchArguments& a) {
    Batch b;
    b.args = a;
    if (a.jobs < 1) throw Error("--jobs must be >= 1");
    if (a.split < 0 || a.split > 81) throw Error("--split must be in 1..81");
    b.files = sceneFiles(a);
    std::map<std::string, std::string> seen;
    for (const std::string& file : b.files) {
        const std::string name = fs::path(file).stem().string();
        if (seen.count(name))
            throw Error("scenes " + seen[name] + " and " + file + " would both write " + name +
                        ".btf.exr");
        seen[name] = file;
        b.names.push_back(name);
    }
    b.dir = a.output;
    if (!a.scene.dry_run) {
        std::error_code ec;
        fs::create_directories(b.dir, ec);
        if (!fs::is_directory(b.dir)) throw Error("-o " + a.output + ": cannot create the folder");
    }
    b.task = taskShare(a.task);
    b.threads_per_job = std::max(1, batchThreads(a.scene.threads) / a.jobs);
    return b;
}

std::vector<Item> batchItems(const Batch& b) {
    std::vector<Item> all;
    const bool slices = b.task && b.args.split > 0;
    for (size_t s = 0; s < b.files.size(); ++s) {
        if (!slices) all.push_back({s, -1});
        for (int i = 0; slices && i < b.args.split; ++i) all.push_back({s, i});
    }
    if (!b.task) return all;
    std::vector<Item> mine;
    for (size_t i : taskItems(*b.task, all.size())) mine.push_back(all[i]);
    return mine;
}

fs::path packagePath(const Batch& b, size_t s) {
    return b.dir / (b.names[s] + ".btf.exr");
}
fs::path statsPath(const Batch& b, size_t s) {
    return b.dir / (b.names[s] + ".stats.json");
}
fs::path partPath(const Batch& b, size_t s, int slice, const char* ext = ".exr") {
    return b.dir / "parts" /
           (b.names[s] + ".part-" + std::to_string(slice) + "-of-" + std::to_string(b.args.split) +
            ext);
}

// Removes what an interrupted run writing `target` left: its temporaries (core/atomic_file.h
// names them ".STEM.tmp-*", a temporary's own temporary "..STEM.tmp-*"), never the target.
void removeTemporaries(const fs::path& target) {
    const fs::path dir = target.parent_path();
    const std::string prefix = target.stem().string() + ".tmp-";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        const size_t start = name.find_first_not_of('.');
        if (start == 0 || start == std::string::npos) continue;
        if (name.compare(start, prefix.size(), prefix) == 0) fs::remove(entry.path(), ec);
    }
}

// Whether `package` reads back valid with `hash`; otherwise `why` says what is wrong.
bool packageIsCurrent(const fs::path& package, const std::string& hash, std::string& why) {
    std::error_code ec;
    if (!fs::exists(package, ec)) {
        why = "no package yet";
        return false;
    }
    // A broken file I/O module is the batch's error, not a package to make again.
    requireFileIo(true);
    try {
        const Package p = readPackage(package);
        if (p.info.content_hash == hash) return true;
        why = p.info.content_hash.empty()
                  ? "the package has no content hash"
                  : "the package was made from another scene or program version";
    } catch (const std::exception& e) {
        why = std::string("the package is not valid: ") + e.what();
    }
    return false;
}

bool partIsCurrent(const fs::path& part, const std::string& hash, int slice, int slices) {
    std::error_code ec;
    if (!fs::exists(part, ec)) return false;
    requireFileIo(true);  // as in packageIsCurrent
    try {
        const RawPartInfo info = readRawPartHeader(part);
        return info.scene_hash == hash && info.slice == slice && info.slices == slices;
    } catch (const std::exception&) {
        return false;
    }
}

// The scene's own run, as btf-synth would do it; throws Error with its message on failure.
json runSceneCommand(SynthArguments a) {
    const json stats = runScene(a);
    if (!stats["error"].is_null()) throw Error(stats["error"].get<std::string>());
    if (stats.contains("stats_error")) throw Error(stats["stats_error"].get<std::string>());
    return stats;
}

SynthArguments sceneArguments(const Batch& b, size_t s) {
    SynthArguments a = b.args.scene;
    a.scene = b.files[s];
    a.threads = 0;  // the job's arena sets it
    return a;
}

// The seconds, rays and package bytes of a finished run's stats.
void record(const json& stats, Result& r) {
    r.seconds += stats["seconds"].value("total", 0.0);
    if (stats.contains("rays")) r.rays += stats["rays"].value("total", 0.0);
    if (stats.contains("package"))
        r.package_bytes = stats["package"].value("package_file_bytes", 0.0);
}

// Traces slice `slice` into its part unless a current part is there; returns whether it traced.
bool traceSlice(const Batch& b, size_t s, int slice, const std::string& hash, Result& r) {
    const fs::path part = partPath(b, s, slice);
    std::error_code ec;
    fs::create_directories(part.parent_path(), ec);
    removeTemporaries(part);
    removeTemporaries(partPath(b, s, slice, ".stats.json"));
    if (partIsCurrent(part, hash, slice, b.args.split)) return false;
    SynthArguments a = sceneArguments(b, s);
    a.raw_out = part.string();
    a.views = std::to_string(slice) + "/" + std::to_string(b.args.split);
    a.stats = partPath(b, s, slice, ".stats.json").string();
    record(runSceneCommand(a), r);
    return true;
}

// Every slice (traced where missing), merged into the package; the parts go afterwards.
void splitScene(const Batch& b, size_t s, const std::string& hash, Result& r) {
    std::error_code ec;
    SynthArguments merge = sceneArguments(b, s);
    for (int i = 0; i < b.args.split; ++i) {
        traceSlice(b, s, i, hash, r);
        merge.parts.push_back(partPath(b, s, i).string());
    }
    merge.output = packagePath(b, s).string();
    merge.stats = statsPath(b, s).string();
    record(runSceneCommand(merge), r);
    for (const std::string& part : merge.parts) fs::remove(part, ec);
}

void processItem(const Batch& b, const Item& item, Result& r) {
    const size_t s = item.scene;
    removeTemporaries(packagePath(b, s));
    removeTemporaries(statsPath(b, s));
    std::vector<std::string> overrides = b.args.scene.sets;
    if (b.args.scene.seed) overrides.push_back("btf.seed=" + std::to_string(*b.args.scene.seed));
    const std::string hash = contentHash(loadScene(b.files[s], overrides));
    if (packageIsCurrent(packagePath(b, s), hash, r.note)) {
        r.status = "skipped";
        r.note = "the package is current";
        std::error_code ec;
        r.package_bytes = double(fs::file_size(packagePath(b, s), ec));
        return;
    }
    if (item.slice >= 0 && !b.args.scene.dry_run) {
        const bool traced = traceSlice(b, s, item.slice, hash, r);
        r.status = traced ? "done" : "skipped";
        if (!traced) r.note = "the part is current";
        return;
    }
    if (b.args.scene.dry_run) {
        runSceneCommand(sceneArguments(b, s));
    } else if (b.args.split > 0) {
        splitScene(b, s, hash, r);
    } else {
        SynthArguments a = sceneArguments(b, s);
        a.output = packagePath(b, s).string();
        a.stats = statsPath(b, s).string();
        record(runSceneCommand(a), r);
    }
    r.status = "done";
}

std::string itemLabel(const Batch& b, const Item& item) {
    if (item.slice < 0) return b.files[item.scene];
    return b.files[item.scene] + " slice " + std::to_string(item.slice) + "/" +
           std::to_string(b.args.split);
}

// Runs one item in an arena of the job's width, turning any failure into its result.
Result runItem(const Batch& b, const Item& item) {
    Result r;
    Timer timer;
    {
        const LogScope scope(b.names[item.scene]);
        tbb::task_arena arena(b.threads_per_job);
        try {
            arena.execute([&] { processItem(b, item, r); });
        } catch (const std::exception& e) {
            r.status = "failed";
            r.error = e.what();
        }
    }
    r.seconds = timer.seconds();
    if (r.status == "failed")
        logError("btf-synth batch: " + itemLabel(b, item) + ": " + r.error);
    else
        logInfo("btf-synth batch: " + itemLabel(b, item) + ": " + r.status + " (" + r.note + ")");
    return r;
}

std::vector<Result> runItems(const Batch& b, const std::vector<Item>& items) {
    std::vector<Result> results(items.size());
    std::atomic<size_t> next{0};
    auto worker = [&] {
        for (size_t i = next++; i < items.size(); i = next++) results[i] = runItem(b, items[i]);
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < std::min<int>(b.args.jobs, int(items.size())); ++j)
        pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
    return results;
}

// User + system CPU seconds of this process so far, all threads.
double cpuSeconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) {
        return double(t.tv_sec) + 1e-6 * double(t.tv_usec);
    };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

json summary(const Batch& b, const std::vector<Item>& items, const std::vector<Result>& results,
             double seconds) {
    json scenes = json::array();
    std::map<std::string, int> counts{{"done", 0}, {"skipped", 0}, {"failed", 0}};
    for (size_t i = 0; i < items.size(); ++i) {
        const Result& r = results[i];
        const Item& item = items[i];
        counts[r.status] += 1;
        scenes.push_back({{"scene", b.files[item.scene]},
                          {"name", b.names[item.scene]},
                          {"slice", item.slice < 0 ? json(nullptr)
                                                   : json(std::to_string(item.slice) + "/" +
                                                          std::to_string(b.args.split))},
                          {"status", r.status},
                          {"error", r.error.empty() ? json(nullptr) : json(r.error)},
                          {"note", r.note},
                          {"seconds", r.seconds},
                          {"rays", r.rays},
                          {"package_bytes", r.package_bytes}});
    }
    json task = nullptr;
    if (b.task)
        task = {{"index", b.task->index}, {"count", b.task->count}, {"from", b.task->source}};
    return {{"command", "btf-synth batch"},
            {"program_version", programVersion()},
            {"output", b.dir.string()},
            {"jobs", b.args.jobs},
            {"threads_per_job", b.threads_per_job},
            {"split", b.args.split},
            {"task", task},
            {"scenes", scenes},
            {"done", counts["done"]},
            {"skipped", counts["skipped"]},
            {"failed", counts["failed"]},
            {"seconds", seconds},
            {"cpu_seconds", cpuSeconds()}};
}

int executeBatch(const BatchArguments& a) {
    Timer timer;
    const SynthArguments& s = a.scene;
    if (s.quiet && s.verbose) throw Error("-q and -v exclude each other");
    if (s.log_format != "text" && s.log_format != "json")
        throw Error("--log-format is '" + s.log_format + "', expected text or json");
    setLogLevel(s.quiet ? LogLevel::Quiet : s.verbose ? LogLevel::Verbose : LogLevel::Normal);
    setLogFormat(s.log_format == "json" ? LogFormat::Json : LogFormat::Text);
    const Batch b = planBatch(a);
    const std::vector<Item> items = batchItems(b);
    const std::vector<Result> results = runItems(b, items);
    const json report = summary(b, items, results, timer.seconds());
    if (!s.dry_run) {
        const std::string file =
            b.task ? "batch.task-" + std::to_string(b.task->index) + ".json" : "batch.json";
        writeTextAtomic(b.dir / file, report.dump(2) + "\n");
    }
    logInfo("btf-synth batch: " + std::to_string(report["done"].get<int>()) + " done, " +
            std::to_string(report["skipped"].get<int>()) + " skipped, " +
            std::to_string(report["failed"].get<int>()) + " failed");
    return report["failed"].get<int>() == 0 ? 0 : 1;
}

}  // namespace

int runBatch(int argc, char** argv) {
    CLI::App app{"btf-synth batch: one package per scene into a folder, resumable",
                 "btf-synth batch"};
    BatchArguments a;
    SynthArguments& s = a.scene;
    app.add_option("scenes", a.scenes, "scene files (JSON, version 1)");
    app.add_option("--list", a.list, "a file listing scene files, one per line");
    app.add_option("-o,--output", a.output,
                   "the folder for NAME.btf.exr, NAME.stats.json, batch.json")
        ->required();
    app.add_option("--jobs", a.jobs, "scenes at once, sharing the threads (default 1)");
    app.add_option("--split", a.split, "trace each scene as N view slices, then merge them");
    app.add_option("--task", a.task,
                   "do task I of N only (default: SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX)")
        ->type_name("I/N");
    app.add_option("--set", s.sets, "override a scene key in every scene (repeatable)")
        ->type_name("KEY=VALUE")
        ->take_all();
    app.add_option("--seed", s.seed, "Monte Carlo seed for every scene");
    app.add_option("--threads", s.threads, "worker threads in all (default: all cores)");
    app.add_option("--max-memory", s.max_memory,
                   "refuse a scene whose estimated peak exceeds this");
    app.add_flag("--dry-run", s.dry_run, "print each scene's estimate and stop");
    app.add_option("--log-format", s.log_format, "text (default) or json: one object per line");
    app.add_flag("-q,--quiet", s.quiet, "errors only");
    app.add_flag("-v,--verbose", s.verbose, "more messages");
    if (const std::optional<int> stop = parseCommandLine(app, argc, argv, "btf-synth batch"))
        return *stop;
    if (s.threads < 0) {
        logError("btf-synth batch: --threads must be >= 1");
        return 1;
    }
    const tbb::global_control thread_limit(tbb::global_control::max_allowed_parallelism,
                                           size_t(batchThreads(s.threads)));
    try {
        return executeBatch(a);
    } catch (const std::exception& e) {
        logError("btf-synth batch: " + std::string(e.what()));
        return 1;
    }
}

}  // namespace btf
