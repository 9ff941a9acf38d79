// btf-synth end to end against a bare Embree loop over its naive rays, in one run, so the
// ratios hold however fast or busy the machine is:
//   - the bare rtcIntersect1 / rtcOccluded1 loop over the naive ray set of the scene (one
//     primary ray per sample, one shadow ray per lit light per hit, as the tracer issues
//     them without the horizon walk, synth/horizon.h), replayed with nothing around it;
//   - `btf-synth SCENE -o X.btf.exr` at the scene's settings as a child process, from its
//     start to the package on disk (wall time from fork to exit, peak RSS as its VmHWM), and the ratio;
//   - the tracer as btf-synth runs it (the horizon table deciding shadow tests without a
//     ray) against the bare loop over the naive rays, and the tracer's Embree calls per
//     covered sample (a primary sample that hit the surface);
//   - stage 2 (synth/stage2.h, no error pass, in the raw BTF's memory, as btf-synth without
//     --stats runs it) at each spp and its ratio to 1 spp;
//   - peak RSS over the raw BTF and the memory model's prediction (synth/memory_model.h) at
//     R = 32, 64 and 128, with the anonymous and file-backed parts of the peak beside it.
//
//   bench-synth_target [SCENE.json] [--spps 1,4,16] [--resolutions 32,64,128]
//                      [--record-views N] [--pairs N] [--quick]
//
// --record-views N records the naive rays of every N-th view only (the bare loop's rays per
// second then times the whole set's count): 16 spp records about 7 GB otherwise. Default: all
// views at spp <= 4, every 4th above. --quick: spp 1 and 4, R 32 and 64. --pairs N (default
// 3): at the scene's spp the bare loop and btf-synth run in turn N times, bare synth bare
// synth ..., and the row is the pair whose ratio is the median: a machine whose speed drifts
// (the same bare loop took 7.3 to 9.1 s here within minutes) moves a pair's two halves
// together.
#include "bench/bare_loop.h"
#include "bench/bench_util.h"
#include "core/log.h"
#include "core/scene.h"
#include "synth/embree_device.h"
#include "synth/memory_model.h"
#include "synth/stage2.h"
#include "synth/trace.h"

#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace {

using namespace btf;
namespace fs = std::filesystem;

struct Options {
    std::string scene = BTF_SOURCE_DIR "/scenes/stones.json";
    std::vector<int> spps{1, 4, 16};
    std::vector<int> resolutions{32, 64, 128};
    int record_views = 0;  // 0: by spp
    int pairs = 3;         // bare loop / btf-synth pairs at the scene's spp
};

// CPU seconds (user + system, all threads) of this process so far: on a shared machine it
// moves less with the other processes than wall time does.
double cpuSeconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// btf-synth as a child process: wall seconds from fork to exit and its peak RSS (bytes),
// with the peaks of its anonymous and file-backed parts, all sampled from /proc every 10 ms
// (the file-backed part is mostly the shared libraries' clean pages, shared with other
// processes and reclaimable; the anonymous part is the data, the allocator and the
// libraries' relocated pages). The peak is the child's VmHWM, its own address space's
// high-water mark, read once it runs btf-synth: wait4's ru_maxrss would also count this
// benchmark's size, which exec records into the child's maximum when it replaces the forked
// copy (the samples before the exec are this process's copy, and skipped likewise).
struct ChildRun {
    double seconds = 0;
    double cpu = 0;  // its user + system seconds
    double peak_bytes = 0;
    double peak_anon_bytes = 0;
    double peak_file_bytes = 0;
};

struct RssSample {
    double peak = 0, anon = 0, file = 0;  // VmHWM, RssAnon, RssFile
};

// The process's resident sizes now, once it runs btf-synth (its Name); false before the
// exec, or once it is gone.
bool sampleRss(pid_t pid, RssSample& out) {
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    std::string key, name;
    if (!(status >> key >> name) || key != "Name:" || name != "btf-synth") return false;
    bool found = false;
    while (status >> key) {
        double kib = 0;
        if (key == "VmHWM:" && status >> kib) out.peak = kib * 1024.0, found = true;
        if (key == "RssAnon:" && status >> kib) out.anon = kib * 1024.0;
        if (key == "RssFile:" && status >> kib) out.file = kib * 1024.0;
    }
    return found;
}

ChildRun runSynth(const std::vector<std::string>& args) {
    const fs::path exe = fs::read_symlink("/proc/self/exe").parent_path() / "btf-synth";
    std::vector<std::string> storage{exe.string()};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : storage) argv.push_back(s.data());
    argv.push_back(nullptr);
    Timer timer;
    const pid_t pid = fork();
    if (pid == 0) {
        // Its stdout (--help's text) is not the benchmark's.
        const int null = open("/dev/null", O_WRONLY);
        if (null >= 0) dup2(null, STDOUT_FILENO);
        execv(argv[0], argv.data());
        _exit(127);
    }
    int status = 0;
    rusage usage{};
    ChildRun run;
    pid_t done = 0;
    // 1 ms at first, so that even --help (10 ms) is sampled after its exec, then 10 ms.
    for (int polls = 0; pid > 0 && (done = wait4(pid, &status, WNOHANG, &usage)) == 0; ++polls) {
        RssSample now;
        if (sampleRss(pid, now)) {
            run.peak_bytes = std::max(run.peak_bytes, now.peak);
            run.peak_anon_bytes = std::max(run.peak_anon_bytes, now.anon);
            run.peak_file_bytes = std::max(run.peak_file_bytes, now.file);
        }
        usleep(polls < 50 ? 1000 : 10000);
    }
    if (done != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw Error("btf-synth failed: " + storage[0]);
    if (run.peak_bytes <= 0)
        throw Error("btf-synth ended before its memory could be sampled: " + storage[0]);
    run.seconds = timer.seconds();
    run.cpu = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
              1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    return run;
}

struct SppRow {
    int spp = 0;
    uint64_t rays = 0, calls = 0, hits = 0;
    double bare = 0, trace = 0, stage2 = 0;              // wall seconds
    double bare_cpu = 0, trace_cpu = 0, stage2_cpu = 0;  // CPU seconds
    ChildRun synth;
    // Every bare loop / btf-synth pair's ratios, wall and CPU, in the order they ran.
    std::vector<double> pair_wall, pair_cpu;
};

SppRow measureSpp(const Options& o, int spp, int pairs, const fs::path& tmp) {
    SppRow row;
    row.spp = spp;
    const Scene scene = loadScene(o.scene, {"btf.spp=" + std::to_string(spp)});
    RawBtf raw;
    const Tracer tracer(scene);
    RayRecorder recorder;
    std::vector<const std::vector<RecordedRay>*> logs;
    uint64_t recorded_rays = 0;
    // The tracer alone as btf-synth runs it (shadow tests the horizon table decides need no
    // ray), then stage 2 on its raw BTF, before the naive rays are recorded (at 4 spp they
    // hold 1.7 GB).
    TraceStats stats;
    const double trace_cpu = cpuSeconds();
    raw = tracer.traceBtf({false, {}, nullptr}, &stats);
    row.trace_cpu = cpuSeconds() - trace_cpu;
    row.trace = stats.trace_seconds;
    const uint64_t traced = stats.primary_rays + stats.shadow_rays + stats.bounce_rays;
    row.rays = traced + stats.horizon_decisions;
    row.hits = stats.hits;
    malloc_trim(0);
    {
        Timer timer;
        const double cpu = cpuSeconds();
        runStage2Consuming(raw, scene, tmp / "stage2.btf.exr", Stage2Options{false, {}});
        row.stage2 = timer.seconds();
        row.stage2_cpu = cpuSeconds() - cpu;
    }
    raw = RawBtf();
    malloc_trim(0);
    {
        // The naive rays recorded and replayed bare. Every decided test is one naive shadow
        // ray (tests/synth/horizon_test.cpp checks the count).
        const int step = o.record_views > 0 ? o.record_views : spp <= 4 ? 1 : 4;
        TraceOptions record{false, {}, nullptr, false};
        for (int v = 0; v < kDirectionCount; v += step) record.views.push_back(v);
        record.record = &recorder;
        TraceStats recorded;
        { const RawBtf unused = tracer.traceBtf(record, &recorded); }
        uint64_t calls = 0;
        for (const auto& log : recorder) calls += log.size();
        for (const auto& log : recorder) logs.push_back(&log);
        recorded_rays = recorded.primary_rays + recorded.shadow_rays + recorded.bounce_rays;
        // The tracer's Embree calls: calls per logical ray (tiled rays split per tile) from
        // the recorded views.
        row.calls = uint64_t(double(calls) * double(traced) / double(recorded_rays));
    }
    // The bare loop over the recorded rays, scaled to the whole set's count.
    const auto bare = [&] {
        const double cpu = cpuSeconds();
        const double wall = bench::bareLoop(tracer.mesh(), logs);
        const double scale = double(row.rays) / double(recorded_rays);
        return std::pair{wall * scale, (cpuSeconds() - cpu) * scale};
    };
    std::vector<std::pair<SppRow, double>> runs;  // each pair's figures and wall ratio
    for (int p = 0; p < pairs; ++p) {
        std::tie(row.bare, row.bare_cpu) = bare();
        row.synth = runSynth({o.scene, "-o", (tmp / "synth.btf.exr").string(), "-q", "--set",
                              "btf.spp=" + std::to_string(spp)});
        row.pair_wall.push_back(row.synth.seconds / row.bare);
        row.pair_cpu.push_back(row.synth.cpu / row.bare_cpu);
        runs.emplace_back(row, row.pair_wall.back());
    }
    // The pair of the median wall ratio (the upper one of an even count).
    std::sort(runs.begin(), runs.end(),
              [](const auto& a, const auto& b) { return a.second < b.second; });
    SppRow median = runs[runs.size() / 2].first;
    median.pair_wall = row.pair_wall;
    median.pair_cpu = row.pair_cpu;
    return median;
}

void printSpp(const std::vector<SppRow>& rows, int scene_spp) {
    std::printf("\n== btf-synth whole run vs bare Embree loop over its naive rays ==\n");
    std::printf("(wall seconds, CPU seconds in brackets; ratios of both)\n");
    std::printf("%4s %10s %16s %16s %13s %16s %13s %9s %16s %11s\n", "spp", "naive rays",
                "bare loop s", "btf-synth s", "synth/bare", "trace s", "bare/trace", "calls/hit",
                "stage 2 s", "s2/s2(1)");
    const SppRow* one = nullptr;
    for (const SppRow& r : rows)
        if (r.spp == 1) one = &r;
    auto pair = [](double wall, double cpu) {
        char text[64];
        std::snprintf(text, sizeof text, "%.2f (%.2f)", wall, cpu);
        return std::string(text);
    };
    auto ratio = [](double a, double b, double c, double d) {
        char text[64];
        std::snprintf(text, sizeof text, "%.3f (%.3f)", a / b, c / d);
        return std::string(text);
    };
    for (const SppRow& r : rows) {
        const std::string s2 =
            one ? ratio(r.stage2, one->stage2, r.stage2_cpu, one->stage2_cpu) : "-";
        std::printf("%4d %10llu %16s %16s %13s %16s %13s %9.2f %16s %11s%s\n", r.spp,
                    (unsigned long long)r.rays, pair(r.bare, r.bare_cpu).c_str(),
                    pair(r.synth.seconds, r.synth.cpu).c_str(),
                    ratio(r.synth.seconds, r.bare, r.synth.cpu, r.bare_cpu).c_str(),
                    pair(r.trace, r.trace_cpu).c_str(),
                    ratio(r.bare, r.trace, r.bare_cpu, r.trace_cpu).c_str(),
                    double(r.calls) / double(std::max<uint64_t>(r.hits, 1)),
                    pair(r.stage2, r.stage2_cpu).c_str(), s2.c_str(),
                    r.spp == scene_spp ? "  <- the scene's" : "");
    }
    for (const SppRow& r : rows) {
        if (r.pair_wall.size() < 2) continue;
        std::printf("spp %d, %zu pairs in turn (bare loop, btf-synth), synth/bare of each:", r.spp,
                    r.pair_wall.size());
        for (size_t p = 0; p < r.pair_wall.size(); ++p)
            std::printf(" %.3f (%.3f)", r.pair_wall[p], r.pair_cpu[p]);
        std::printf("; the row above is the pair of the median wall ratio\n");
    }
    std::printf(
        "calls/hit: the tracer's Embree calls per covered sample. Targets at the scene's spp: "
        "synth/bare <= "
        "1.0, bare/trace >= 0.9, stage 2 at 4 spp <= 1.25 x 1 spp\n");
}

void printMemory(const Options& o, const std::vector<SppRow>& rows, int scene_spp,
                 const fs::path& tmp) {
    std::printf("\n== Peak RSS of btf-synth at the scene's spp against the raw BTF ==\n");
    const double mib = 1024.0 * 1024.0;
    const ChildRun floor = runSynth({"--help"});
    std::printf(
        "libraries alone (btf-synth --help): peak %.1f MiB, of it anonymous %.1f, "
        "file-backed %.1f\n",
        floor.peak_bytes / mib, floor.peak_anon_bytes / mib, floor.peak_file_bytes / mib);
    std::printf("%5s %10s %10s %8s %10s %9s %10s %10s %10s\n", "R", "raw MiB", "peak MiB",
                "peak/raw", "anon MiB", "anon/raw", "file MiB", "model MiB", "model/peak");
    for (int r : o.resolutions) {
        const Scene scene = loadScene(o.scene, {"btf.resolution=" + std::to_string(r)});
        const MemoryEstimate model = estimatePeakMemory(scene);
        ChildRun run;
        bool reused = false;
        for (const SppRow& row : rows)
            if (row.spp == scene_spp && r == scene.btf.resolution &&
                r == loadScene(o.scene).btf.resolution) {
                run = row.synth;
                reused = true;
            }
        if (!reused)
            run = runSynth({o.scene, "-o", (tmp / "memory.btf.exr").string(), "-q", "--set",
                            "btf.resolution=" + std::to_string(r)});
        const double raw = double(model.raw_btf);
        std::printf("%5d %10.1f %10.1f %8.3f %10.1f %9.3f %10.1f %10.1f %10.3f\n", r, raw / mib,
                    run.peak_bytes / mib, run.peak_bytes / raw, run.peak_anon_bytes / mib,
                    run.peak_anon_bytes / raw, run.peak_file_bytes / mib, double(model.peak) / mib,
                    double(model.peak) / run.peak_bytes);
    }
    std::printf(
        "target: peak/raw <= 1.5 at the scene's R (anon, file: peaks sampled every 10 "
        "ms)\n");
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto list = [&](const char* flag) {
            if (i + 1 >= argc) throw Error(std::string(flag) + " needs a value");
            std::vector<int> v;
            for (const std::string& item : bench::split(argv[++i], ','))
                v.push_back(bench::parseCount(item, flag, 1, 65536));
            return v;
        };
        if (a == "--spps")
            o.spps = list("--spps");
        else if (a == "--resolutions")
            o.resolutions = list("--resolutions");
        else if (a == "--record-views" && i + 1 < argc)
            o.record_views = bench::parseCount(argv[++i], "--record-views", 1, kDirectionCount);
        else if (a == "--pairs" && i + 1 < argc)
            o.pairs = bench::parseCount(argv[++i], "--pairs", 1, 25);
        else if (a == "--quick") {
            o.spps = {1, 4};
            o.resolutions = {32, 64};
        } else if (!a.empty() && a[0] != '-')
            o.scene = a;
        else
            throw Error("unknown flag " + a);
    }
    return o;
}

int run(int argc, char** argv) {
    const Options o = parse(argc, argv);
    setLogLevel(LogLevel::Quiet);
    const fs::path tmp =
        fs::temp_directory_path() / ("bench-synth_target-" + std::to_string(getpid()));
    fs::create_directories(tmp);
    const int scene_spp = loadScene(o.scene).btf.spp;
    std::printf("scene %s, its spp %d, %d threads\n", o.scene.c_str(), scene_spp,
                tbb::this_task_arena::max_concurrency());
    std::vector<SppRow> rows;
    for (int spp : o.spps) {
        rows.push_back(measureSpp(o, spp, spp == scene_spp ? o.pairs : 1, tmp));
        std::fflush(stdout);
    }
    printSpp(rows, scene_spp);
    printMemory(o, rows, scene_spp, tmp);
    fs::remove_all(tmp);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return btf::bench::guardedMain("bench-synth_target", run, argc, argv);
}
