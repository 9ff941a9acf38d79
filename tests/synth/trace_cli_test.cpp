// btf-synth's command line (synth/cli.h) for stage 1: --image, --raw-out, --stats, failures
// (one stderr line, non-zero status, no output file) and an interrupted run.
#include "core/image.h"
#include "core/math.h"
#include "core/scene.h"
#include "synth/cli.h"
#include "synth/raw_io.h"
#include "synth/trace.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace btf {
namespace {

namespace fs = std::filesystem;

const std::string kPlane = BTF_SOURCE_DIR "/scenes/plane.json";
const std::string kStones = BTF_SOURCE_DIR "/scenes/stones.json";

struct SynthRun {
    int status;
    std::string err;
};

SynthRun synth(const std::vector<std::string>& args) {
    testing::internal::CaptureStderr();
    const int status = runSynth(args);
    return {status, testing::internal::GetCapturedStderr()};
}

int lineCount(const std::string& s) {
    return int(std::count(s.begin(), s.end(), '\n'));
}

int fileCount(const fs::path& dir) {
    int n = 0;
    for (const auto& entry : fs::directory_iterator(dir)) n += entry.is_regular_file();
    return n;
}

TEST(SynthCli, ImageMatchesTheLibrary) {
    const auto dir = test::tempDir("cli_image");
    const std::vector<std::string> sets{"--set", "btf.resolution=16", "--set", "height.size=32",
                                        "--set", "btf.spp=2"};
    std::vector<std::string> args{
        kStones, "--image", "30,45:60,-90", "-o", (dir / "img.exr").string(), "-q"};
    args.insert(args.end(), sets.begin(), sets.end());
    const SynthRun run = synth(args);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(run.err, "");  // -q
    const Image image = readImage(dir / "img.exr");
    ASSERT_EQ(image.channels, 4);
    const Scene scene = loadScene(kStones, {"btf.resolution=16", "height.size=32", "btf.spp=2"});
    // phi -90 is 270 (the CLI wraps it)
    const Image expected =
        renderImage(scene, {radians(30.0f), radians(45.0f)}, {radians(60.0f), radians(270.0f)});
    ASSERT_EQ(image.data.size(), expected.data.size());
    for (size_t i = 0; i < image.data.size(); ++i) ASSERT_EQ(image.data[i], expected.data[i]) << i;
}

TEST(SynthCli, RawOutAndStats) {
    const auto dir = test::tempDir("cli_raw");
    const SynthRun run =
        synth({kPlane, "--set", "btf.resolution=8", "--raw-out", (dir / "raw.exr").string(),
               "--stats", (dir / "stats.json").string(), "--threads", "1", "-q"});
    ASSERT_EQ(run.status, 0) << run.err;
    const RawBtf raw = readRawBtf(dir / "raw.exr");
    EXPECT_EQ(raw.resolution, 8);
    const Scene scene = loadScene(kPlane, {"btf.resolution=8"});
    const RawBtf expected = traceBtf(scene, {false, {}, nullptr});
    EXPECT_EQ(std::memcmp(raw.rgb.data(), expected.rgb.data(), raw.rgb.size() * sizeof(float)), 0);
    std::ifstream in(dir / "stats.json");
    const auto stats = nlohmann::json::parse(in);
    EXPECT_TRUE(stats["error"].is_null());
    EXPECT_EQ(stats["rays"]["primary"], 81 * 8 * 8);
    EXPECT_EQ(stats["rays"]["shadow"], 0);  // a flat plane: no shadow rays
    EXPECT_EQ(stats["rays"]["bounce"], 0);
    EXPECT_EQ(stats["threads"], 1);
    for (const char* stage : {"load", "setup", "trace", "write_raw", "total"})
        EXPECT_TRUE(stats["seconds"][stage].is_number()) << stage;
    EXPECT_GT(stats["peak_memory_bytes"].get<double>(), 0.0);
    EXPECT_EQ(stats["sizes"]["raw_btf_bytes"], (81 * 81 * 64 * 3 + 81 * 64) * 4);
}

TEST(SynthCli, FailuresSayOneLineAndWriteNothing) {
    const auto dir = test::tempDir("cli_fail");
    const std::string out = (dir / "out.exr").string();
    struct Case {
        std::vector<std::string> args;
        int status;
        const char* says;
    };
    const std::vector<Case> cases{
        {{(dir / "missing.json").string(), "--raw-out", out}, 1, "missing.json"},
        {{kPlane, "--image", "30;45:60,0", "-o", out}, 1, "--image"},
        {{kPlane, "--image", "95,0:60,0", "-o", out}, 1, "theta"},
        {{kPlane, "--image", "30,0:60,0"}, 1, "needs -o"},
        {{kPlane}, 1, "nothing to do"},
        {{kPlane, "--from-raw", (dir / "none.exr").string(), "-o", (dir / "x.btf.exr").string()},
         1,
         "none.exr"},
        {{kPlane, "--raw-out", (dir / "no/such/folder/raw.exr").string()}, 1, "does not exist"},
        {{kPlane, "--set", "btf.spp=-3", "--raw-out", out}, 1, "spp"},
        {{kPlane, "--set", "no.such.key=1", "--raw-out", out}, 1, "no"},
        {{kPlane, "--raw-out", out, "-q", "-v"}, 1, "-q"},
        {{kPlane, "--bogus"}, 2, "bogus"},
    };
    for (const Case& c : cases) {
        std::vector<std::string> args = c.args;
        args.push_back("--stats");
        args.push_back((dir / "stats.json").string());
        const SynthRun run = synth(args);
        EXPECT_EQ(run.status, c.status) << c.args[0] << " ... " << run.err;
        EXPECT_EQ(lineCount(run.err), 1) << run.err;
        EXPECT_EQ(run.err.rfind("btf-synth: ", 0), 0u) << run.err;
        EXPECT_NE(run.err.find(c.says), std::string::npos) << run.err;
        EXPECT_FALSE(fs::exists(out)) << run.err;
        if (c.status == 1) {
            // --stats reports the failure
            std::ifstream in(dir / "stats.json");
            const auto stats = nlohmann::json::parse(in);
            EXPECT_TRUE(stats["error"].is_string()) << run.err;
            fs::remove(dir / "stats.json");
        }
        EXPECT_EQ(fileCount(dir), 0) << run.err;
    }
}

TEST(SynthCli, InterruptLeavesNoPartialFile) {
    const fs::path binary = test::binPath("btf-synth");
    if (!fs::exists(binary)) GTEST_SKIP() << "btf-synth not built";
    const auto dir = test::tempDir("cli_interrupt");
    const std::string raw = (dir / "raw.exr").string();
    // R = 64 makes the raw file 320 MB: its write lasts long enough to be interrupted.
    std::vector<std::string> args{binary.string(), kPlane, "--set", "btf.resolution=64",
                                  "--raw-out",     raw,    "-q"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid;
    ASSERT_EQ(posix_spawn(&pid, binary.c_str(), nullptr, nullptr, argv.data(), environ), 0);
    // Wait for the temporary to appear, then interrupt.
    bool saw_temporary = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!saw_temporary && std::chrono::steady_clock::now() < deadline) {
        for (const auto& entry : fs::directory_iterator(dir))
            saw_temporary |= entry.path().filename().string().find(".tmp-") != std::string::npos;
        if (!saw_temporary) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    kill(pid, SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!saw_temporary) GTEST_SKIP() << "the run finished before its temporary was seen";
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGINT) << status;
    EXPECT_EQ(fileCount(dir), 0);  // neither the raw file nor its temporary
}

// --log-format json: every stderr line is one JSON object (info lines and progress with an
// ETA); the text format keeps its plain lines when stderr is not a terminal (it is a pipe
// here).
TEST(SynthCli, JsonLogIsOneObjectPerLine) {
    const auto dir = test::tempDir("cli_json_log");
    const std::vector<std::string> small{"--set", "btf.resolution=8", "--set", "height.size=32",
                                         "--set", "btf.spp=1"};
    std::vector<std::string> args{kStones, "-o", (dir / "s.btf.exr").string(), "--log-format",
                                  "json"};
    args.insert(args.end(), small.begin(), small.end());
    const SynthRun run = synth(args);
    ASSERT_EQ(run.status, 0) << run.err;
    std::istringstream in(run.err);
    std::string line;
    int progress = 0, info = 0;
    while (std::getline(in, line)) {
        const auto object = nlohmann::json::parse(line, nullptr, false);
        ASSERT_TRUE(object.is_object()) << line;
        progress += object["level"] == "progress";
        info += object["level"] == "info";
        if (object["level"] == "progress") {
            EXPECT_TRUE(object["stage"].is_string()) << line;
            EXPECT_TRUE(object.contains("eta_s")) << line;
            EXPECT_LE(object["progress"].get<double>(), 1.0) << line;
        }
    }
    EXPECT_GT(progress, 0);
    EXPECT_GT(info, 0);
    args = {kPlane, "--raw-out", (dir / "r.exr").string()};
    args.insert(args.end(), small.begin(), small.end());
    const SynthRun text = synth(args);
    EXPECT_NE(text.err.find("trace: 100%\n"), std::string::npos) << text.err;
    EXPECT_EQ(text.err.find('\r'), std::string::npos) << text.err;  // no bar off a terminal
    const SynthRun bad =
        synth({kPlane, "--raw-out", (dir / "x.exr").string(), "--log-format", "xml"});
    EXPECT_EQ(bad.status, 1);
    EXPECT_NE(bad.err.find("--log-format"), std::string::npos) << bad.err;
}

// --dry-run: the estimate on stdout, no output file; --max-memory below the estimate refuses
// before any work with the figure.
TEST(SynthCli, DryRunEstimatesAndMaxMemoryRefuses) {
    const auto dir = test::tempDir("cli_dry_run");
    const std::string out = (dir / "s.btf.exr").string();
    testing::internal::CaptureStdout();
    const SynthRun run = synth({kStones, "-o", out, "--dry-run", "--set", "btf.resolution=32",
                                "--set", "height.size=64", "--set", "btf.spp=2"});
    const std::string printed = testing::internal::GetCapturedStdout();
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_FALSE(fs::exists(out));
    const auto estimate = nlohmann::json::parse(printed);
    EXPECT_EQ(estimate["rays"]["primary"], 81 * 32 * 32 * 2);  // exact: views x pixels x spp
    EXPECT_GE(estimate["rays"]["total"], estimate["rays"]["primary"]);
    EXPECT_GT(estimate["seconds"]["total"].get<double>(), 0.0);
    EXPECT_GT(estimate["peak_memory_bytes"].get<double>(), 81.0 * 81 * 32 * 32 * 3 * 4);
    EXPECT_GT(estimate["package_bytes"].get<double>(), 0.0);
    EXPECT_EQ(estimate["calibration"]["resolution"], 16);

    const SynthRun refused = synth({kStones, "-o", out, "--max-memory", "1M"});
    EXPECT_EQ(refused.status, 1);
    EXPECT_EQ(lineCount(refused.err), 1) << refused.err;
    EXPECT_NE(refused.err.find("--max-memory allows 1 MiB"), std::string::npos) << refused.err;
    EXPECT_FALSE(fs::exists(out));
    for (const char* bad : {"0", "12Q", "-5G"}) {
        const SynthRun malformed = synth({kStones, "-o", out, "--max-memory", bad});
        EXPECT_EQ(malformed.status, 1) << bad;
    }
    const SynthRun no_raw = synth({kStones, "--views", "1/4", "-o", out});
    EXPECT_EQ(no_raw.status, 1);
    EXPECT_NE(no_raw.err.find("--views I/N"), std::string::npos) << no_raw.err;
    const SynthRun bad_slice = synth({kStones, "--views", "4/4", "--raw-out", out});
    EXPECT_NE(bad_slice.err.find("0 <= I < N <= 81"), std::string::npos) << bad_slice.err;
}

}  // namespace
}  // namespace btf
