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

}  // namespace
}  // namespace btf
