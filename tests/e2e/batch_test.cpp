// btf-synth batch and merge (synth/batch.h, synth/merge.h): slices merged into the package a
// single process makes, resume by content hash, failures reported one line each while the
// rest go on, and a batch killed at random points (kill -9) that ends bit-identical with
// nothing half-written. Small scenes keep it to seconds.
#include "batch_compare.h"
#include "core/package.h"
#include "synth/cli.h"
#include "synth/task.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <random>
#include <set>
#include <thread>

extern char** environ;

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kPlane = BTF_SOURCE_DIR "/scenes/plane.json";
const std::string kStones = BTF_SOURCE_DIR "/scenes/stones.json";
const std::string kGroove = BTF_SOURCE_DIR "/scenes/vgroove.json";
// R = 8 (the smallest), a 32^2 height map, 1 spp: a scene in well under a second.
const std::vector<std::string> kSmall{"--set", "btf.resolution=8", "--set", "height.size=32",
                                      "--set", "btf.spp=1"};

struct SynthRun {
    int status;
    std::string err;
};

SynthRun synth(std::vector<std::string> args, const std::vector<std::string>& settings = kSmall) {
    args.insert(args.end(), settings.begin(), settings.end());
    testing::internal::CaptureStderr();
    const int status = runSynth(args);
    return {status, testing::internal::GetCapturedStderr()};
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::string line;
    std::istringstream in(text);
    while (std::getline(in, line)) out.push_back(line);
    return out;
}

json readJson(const fs::path& file) {
    std::ifstream in(file);
    return json::parse(in);
}

// Names in `dir` starting with '.': the temporaries of core/atomic_file.h.
std::vector<std::string> hiddenFiles(const fs::path& dir) {
    std::vector<std::string> hidden;
    if (!fs::is_directory(dir)) return hidden;
    for (const auto& entry : fs::recursive_directory_iterator(dir))
        if (entry.path().filename().string()[0] == '.') hidden.push_back(entry.path().string());
    return hidden;
}

std::string part(const fs::path& dir, int i, int n = 4) {
    return (dir / ("part_" + std::to_string(i) + "_of_" + std::to_string(n) + ".exr")).string();
}

void traceSlices(const std::string& scene, const fs::path& dir, int n) {
    for (int i = 0; i < n; ++i) {
        const SynthRun run = synth({scene, "--views", std::to_string(i) + "/" + std::to_string(n),
                                    "--raw-out", part(dir, i, n), "-q"});
        ASSERT_EQ(run.status, 0) << run.err;
    }
}

TEST(Batch, SlicesMergeIntoTheSingleProcessPackage) {
    const auto dir = test::tempDir("split");
    const std::string single = (dir / "single.btf.exr").string();
    ASSERT_EQ(synth({kStones, "-o", single, "-q"}).status, 0);
    traceSlices(kStones, dir, 4);
    // Any order of the parts gives the same package.
    const std::string merged = (dir / "merged.btf.exr").string();
    const SynthRun merge = synth({"merge", kStones, part(dir, 2), part(dir, 0), part(dir, 3),
                                  part(dir, 1), "-o", merged, "-q"});
    ASSERT_EQ(merge.status, 0) << merge.err;
    EXPECT_EQ(test::packageDifference(single, merged), "");
    EXPECT_FALSE(readPackage(merged).info.content_hash.empty());

    // The batch's own split, in one process and as four tasks plus a merging run.
    const SynthRun whole =
        synth({"batch", kStones, "-o", (dir / "whole").string(), "--split", "4", "-q"});
    ASSERT_EQ(whole.status, 0) << whole.err;
    EXPECT_EQ(test::packageDifference(single, dir / "whole" / "stones.btf.exr"), "");
    EXPECT_EQ(test::rawParts(dir / "whole" / "parts"), 0);  // the parts go once merged
    const std::string tasks = (dir / "tasks").string();
    for (int i = 0; i < 4; ++i) {
        const SynthRun task = synth({"batch", kStones, "-o", tasks, "--split", "4", "--task",
                                     std::to_string(i) + "/4", "-q"});
        ASSERT_EQ(task.status, 0) << task.err;
        EXPECT_TRUE(fs::exists(dir / "tasks" / ("batch.task-" + std::to_string(i) + ".json")));
    }
    EXPECT_FALSE(fs::exists(dir / "tasks" / "stones.btf.exr"));  // tasks never merge
    ASSERT_EQ(synth({"batch", kStones, "-o", tasks, "--split", "4", "-q"}).status, 0);
    EXPECT_EQ(test::packageDifference(single, dir / "tasks" / "stones.btf.exr"), "");
    EXPECT_EQ(hiddenFiles(dir), std::vector<std::string>{});
}

TEST(Batch, MergeRefusesBadPartsInOneLine) {
    const auto dir = test::tempDir("merge_refusals");
    traceSlices(kStones, dir, 4);
    const auto foreign = dir / "plane";
    fs::create_directories(foreign);
    traceSlices(kPlane, foreign, 4);
    const std::string raw = (dir / "whole_raw.exr").string();
    ASSERT_EQ(synth({kStones, "--raw-out", raw, "-q"}).status, 0);
    const std::string out = (dir / "merged.btf.exr").string();
    struct Case {
        std::vector<std::string> parts;
        const char* says;
    };
    const std::vector<Case> cases{
        {{part(foreign, 0), part(dir, 1), part(dir, 2), part(dir, 3)}, "another scene"},
        {{part(dir, 0), part(dir, 1), part(dir, 2)}, "slice 3/4 (views 3,7,"},
        {{part(dir, 0), part(dir, 1), part(dir, 1), part(dir, 2), part(dir, 3)}, "holds view 1,"},
        {{raw}, "is a whole raw BTF"},
        {{(dir / "none.exr").string()}, "file not found"},
    };
    for (const Case& c : cases) {
        std::vector<std::string> args{"merge", kStones};
        args.insert(args.end(), c.parts.begin(), c.parts.end());
        args.insert(args.end(), {"-o", out});
        const SynthRun run = synth(args);
        EXPECT_EQ(run.status, 1) << run.err;
        ASSERT_EQ(lines(run.err).size(), 1u) << run.err;
        EXPECT_EQ(run.err.rfind("btf-synth: ", 0), 0u) << run.err;
        EXPECT_NE(run.err.find(c.says), std::string::npos) << run.err;
        EXPECT_FALSE(fs::exists(out));
    }
    // A slice is not a raw BTF for --from-raw either.
    const SynthRun from_raw = synth({kStones, "--from-raw", part(dir, 0), "-o", out});
    EXPECT_EQ(from_raw.status, 1);
    EXPECT_NE(from_raw.err.find("btf-synth merge"), std::string::npos) << from_raw.err;
    EXPECT_EQ(hiddenFiles(dir), std::vector<std::string>{});
}

TEST(Batch, ResumesByContentHash) {
    const auto dir = test::tempDir("resume");
    const std::string out = (dir / "out").string();
    const SynthRun first = synth({"batch", kPlane, kStones, kGroove, "-o", out, "-q"});
    ASSERT_EQ(first.status, 0) << first.err;
    json summary = readJson(dir / "out" / "batch.json");
    EXPECT_EQ(summary["done"], 3);
    for (const json& scene : summary["scenes"]) {
        EXPECT_EQ(scene["status"], "done") << scene.dump();
        EXPECT_GT(scene["rays"].get<double>(), 0.0);
        EXPECT_GT(scene["package_bytes"].get<double>(), 0.0);
        EXPECT_TRUE(fs::exists(dir / "out" / (scene["name"].get<std::string>() + ".stats.json")));
    }
    fs::copy(dir / "out", dir / "first", fs::copy_options::recursive);

    // Finished: all skipped, nothing rewritten.
    const auto stamp = fs::last_write_time(dir / "out" / "stones.btf.exr");
    ASSERT_EQ(synth({"batch", kPlane, kStones, kGroove, "-o", out, "-q"}).status, 0);
    summary = readJson(dir / "out" / "batch.json");
    EXPECT_EQ(summary["skipped"], 3);
    EXPECT_EQ(fs::last_write_time(dir / "out" / "stones.btf.exr"), stamp);

    // A truncated package and a missing one are redone, the valid one is not; another seed
    // changes the hash, so every package is redone.
    fs::resize_file(dir / "out" / "stones.btf.exr", 1000);
    fs::remove(dir / "out" / "vgroove.btf.exr");
    ASSERT_EQ(synth({"batch", kPlane, kStones, kGroove, "-o", out, "-q"}).status, 0);
    summary = readJson(dir / "out" / "batch.json");
    EXPECT_EQ(summary["skipped"], 1);
    EXPECT_EQ(summary["done"], 2);
    for (const char* name : {"plane", "stones", "vgroove"})
        EXPECT_EQ(test::packageDifference(dir / "first" / (std::string(name) + ".btf.exr"),
                                          dir / "out" / (std::string(name) + ".btf.exr")),
                  "")
            << name;
    std::vector<std::string> reseeded = kSmall;
    reseeded.insert(reseeded.end(), {"--seed", "5"});
    ASSERT_EQ(synth({"batch", kPlane, kStones, kGroove, "-o", out, "-q"}, reseeded).status, 0);
    EXPECT_EQ(readJson(dir / "out" / "batch.json")["done"], 3);

    // Two at a time, from a list: the same packages.
    std::ofstream(dir / "list.txt") << "# three scenes\n"
                                    << kPlane << "\n\n"
                                    << kStones << "\n"
                                    << kGroove << "\n";
    const SynthRun jobs = synth({"batch", "--list", (dir / "list.txt").string(), "-o",
                                 (dir / "jobs").string(), "--jobs", "2", "-q"});
    ASSERT_EQ(jobs.status, 0) << jobs.err;
    for (const char* name : {"plane", "stones", "vgroove"})
        EXPECT_EQ(test::packageDifference(dir / "first" / (std::string(name) + ".btf.exr"),
                                          dir / "jobs" / (std::string(name) + ".btf.exr")),
                  "")
            << name;
    EXPECT_EQ(readJson(dir / "jobs" / "batch.json")["jobs"], 2);
}

TEST(Batch, BadScenesFailOneLineEachAndTheRestGoOn) {
    const auto dir = test::tempDir("bad_input");
    std::ofstream(dir / "malformed.json") << "{\"version\": 1, \"height\": ";
    std::ofstream(dir / "invalid.json") << "{\"version\": 1, \"no_such_key\": 3}";
    const std::string missing = (dir / "missing.json").string();
    const std::string out = (dir / "out").string();
    const SynthRun run = synth({"batch", kPlane, missing, (dir / "malformed.json").string(),
                                (dir / "invalid.json").string(), kStones, "-o", out, "-q"});
    EXPECT_EQ(run.status, 1);
    const std::vector<std::string> err = lines(run.err);
    ASSERT_EQ(err.size(), 3u) << run.err;  // -q: errors only, one per bad scene
    for (const char* name : {"missing.json", "malformed.json", "invalid.json"}) {
        int mentions = 0;
        for (const std::string& line : err) mentions += line.find(name) != std::string::npos;
        EXPECT_EQ(mentions, 1) << name << "\n" << run.err;
    }
    for (const std::string& line : err) EXPECT_EQ(line.rfind("btf-synth batch: ", 0), 0u) << line;
    const json summary = readJson(dir / "out" / "batch.json");
    EXPECT_EQ(summary["done"], 2);
    EXPECT_EQ(summary["failed"], 3);
    for (const json& scene : summary["scenes"])
        EXPECT_EQ(scene["error"].is_string(), scene["status"] == "failed") << scene.dump();
    EXPECT_TRUE(readPackage(dir / "out" / "plane.btf.exr").info.resolution == 8);
    EXPECT_TRUE(readPackage(dir / "out" / "stones.btf.exr").info.resolution == 8);
    // Two scenes that would write one package: refused before any work.
    const SynthRun twice = synth({"batch", kPlane, kPlane, "-o", (dir / "twice").string(), "-q"});
    EXPECT_EQ(twice.status, 1);
    EXPECT_NE(twice.err.find("would both write plane.btf.exr"), std::string::npos) << twice.err;
}

// Starts args[0] with args; with `err`, its stderr comes through a pipe read from *err.
pid_t spawn(const std::vector<std::string>& args, FILE** err = nullptr) {
    std::vector<std::string> storage = args;
    std::vector<char*> argv;
    for (auto& a : storage) argv.push_back(a.data());
    argv.push_back(nullptr);
    int fds[2] = {-1, -1};
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (err && pipe(fds) == 0) {
        posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
        posix_spawn_file_actions_addclose(&actions, fds[0]);
    }
    pid_t pid = -1;
    posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (err) {
        close(fds[1]);
        *err = fdopen(fds[0], "r");
    }
    return pid;
}

// Runs the batch and kill -9s it at the first stderr line (--log-format json) holding every
// one of `markers`; returns whether such a line came before the batch ended.
bool killAt(const std::vector<std::string>& args, const std::vector<std::string>& markers) {
    FILE* err = nullptr;
    const pid_t pid = spawn(args, &err);
    char* line = nullptr;
    size_t size = 0;
    bool seen = false;
    while (!seen && getline(&line, &size, err) > 0) {
        seen = true;
        for (const std::string& marker : markers)
            seen &= std::string(line).find(marker) != std::string::npos;
    }
    kill(pid, SIGKILL);
    free(line);
    fclose(err);
    int status = 0;
    waitpid(pid, &status, 0);
    return seen;
}

// Whatever a killed run left is a whole package or nothing.
void expectWholePackages(const fs::path& dir) {
    for (const char* name : {"plane", "stones", "vgroove"}) {
        const fs::path package = dir / (std::string(name) + ".btf.exr");
        if (fs::exists(package)) {
            EXPECT_NO_THROW(readPackage(package)) << name;
        }
    }
}

TEST(Batch, KilledAtRandomPointsEndsBitIdentical) {
    const fs::path binary = test::binPath("btf-synth");
    if (!fs::exists(binary)) GTEST_SKIP() << "btf-synth not built";
    const auto dir = test::tempDir("killed");
    // R = 16: long enough (about a second per scene) for kills to land in trace, stage 2 and
    // the writes.
    std::vector<std::string> args{binary.string(),
                                  "batch",
                                  kPlane,
                                  kStones,
                                  kGroove,
                                  "--log-format",
                                  "json",
                                  "--set",
                                  "btf.resolution=16",
                                  "--set",
                                  "height.size=64",
                                  "--set",
                                  "btf.spp=1",
                                  "-o"};
    std::vector<std::string> reference = args;
    reference.push_back((dir / "reference").string());
    const auto start = std::chrono::steady_clock::now();
    int status = 0;
    FILE* quiet = nullptr;
    const pid_t first = spawn(reference, &quiet);
    while (fgetc(quiet) != EOF) {
    }
    fclose(quiet);
    waitpid(first, &status, 0);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    args.push_back((dir / "killed").string());
    // In each stage of the scene at work: half-way through the trace, half-way through stage
    // 2, and between stage 2's package and the stamped package's write.
    const std::vector<std::string> trace{"\"stage\":\"trace\"", "\"progress\":0.5"};
    const std::vector<std::string> compress{"\"stage\":\"compress\"", "\"progress\":0.5"};
    const std::vector<std::string> write{"stage 2: "};
    for (const auto& markers : {trace, compress, write, trace, write}) {
        EXPECT_TRUE(killAt(args, markers)) << markers.front();
        expectWholePackages(dir / "killed");
    }
    // And at fixed pseudo-random times across a run.
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> when(0.0, seconds);
    for (int k = 0; k < 4; ++k) {
        FILE* err = nullptr;
        const pid_t pid = spawn(args, &err);
        std::this_thread::sleep_for(std::chrono::duration<double>(when(rng)));
        kill(pid, SIGKILL);
        fclose(err);
        waitpid(pid, &status, 0);
        expectWholePackages(dir / "killed");
    }
    FILE* err = nullptr;
    const pid_t last = spawn(args, &err);
    while (fgetc(err) != EOF) {
    }
    fclose(err);
    waitpid(last, &status, 0);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    for (const char* name : {"plane", "stones", "vgroove"})
        EXPECT_EQ(test::packageDifference(dir / "reference" / (std::string(name) + ".btf.exr"),
                                          dir / "killed" / (std::string(name) + ".btf.exr")),
                  "")
            << name;
    EXPECT_EQ(hiddenFiles(dir / "killed"), std::vector<std::string>{});
}

TEST(Task, SharesAndSlices) {
    EXPECT_EQ(parseShare("2/4", "--views", 81).index, 2);
    for (const char* bad : {"4/4", "-1/4", "1/0", "1", "a/b", "1/82", "1/4x"})
        EXPECT_NE(test::errorOf([&] { parseShare(bad, "--views", 81); }).find("--views"),
                  std::string::npos)
            << bad;
    // Every N: the slices cover the 81 views exactly once.
    for (int n = 1; n <= 81; ++n) {
        std::multiset<int> seen;
        for (int i = 0; i < n; ++i)
            for (int v : sliceViews({i, n, ""})) seen.insert(v);
        ASSERT_EQ(seen.size(), 81u) << n;
        for (int v = 0; v < 81; ++v) ASSERT_EQ(seen.count(v), 1u) << n << " " << v;
    }
    EXPECT_EQ(taskItems({1, 3, ""}, 8), (std::vector<size_t>{1, 4, 7}));
    EXPECT_EQ(taskItems({5, 0, ""}, 8), (std::vector<size_t>{5}));
    EXPECT_EQ(taskItems({9, 0, ""}, 8), (std::vector<size_t>{}));
}

TEST(Task, FromTheSchedulersEnvironment) {
    for (const char* name : {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN",
                             "SLURM_ARRAY_TASK_COUNT", "JOB_COMPLETION_INDEX"})
        unsetenv(name);
    EXPECT_FALSE(taskShare("").has_value());
    setenv("JOB_COMPLETION_INDEX", "3", 1);
    EXPECT_EQ(taskShare("")->index, 3);
    EXPECT_EQ(taskShare("")->count, 0);  // Kubernetes says no count: task 3 does item 3
    setenv("SLURM_ARRAY_TASK_ID", "7", 1);
    setenv("SLURM_ARRAY_TASK_MIN", "5", 1);
    setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
    EXPECT_EQ(taskShare("")->index, 2);  // Slurm first
    EXPECT_EQ(taskShare("")->count, 4);
    EXPECT_EQ(taskShare("1/2")->index, 1);  // --task wins
    setenv("SLURM_ARRAY_TASK_ID", "9", 1);
    EXPECT_NE(test::errorOf([] { taskShare(""); }).find("outside the array"), std::string::npos);
    setenv("SLURM_ARRAY_TASK_ID", "x", 1);
    EXPECT_NE(test::errorOf([] { taskShare(""); }).find("not a whole number"), std::string::npos);
    for (const char* name : {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN",
                             "SLURM_ARRAY_TASK_COUNT", "JOB_COMPLETION_INDEX"})
        unsetenv(name);
}

}  // namespace
}  // namespace btf
