// Crash-safe writes (README, "Hardening"): every command (btf-synth -o, --raw-out, merge,
// batch, btf-check, btf-export's UTIA folder, zip and Bonn file) killed with SIGKILL at
// pseudo-random points leaves each output whole or absent under its final name, never
// truncated; the next run removes the temporaries the killed ones left (core/atomic_file.h).
// A file-size limit (RLIMIT_FSIZE) and a full disk (a small tmpfs, where the test may mount
// one) fail a write with one line and exit 1, leave no file under the final name and keep
// the earlier one.
#include "core/image.h"
#include "core/package.h"
#include "synth/raw_io.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <thread>

namespace btf {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kPlane = BTF_SOURCE_DIR "/scenes/plane.json";
const std::string kGroove = BTF_SOURCE_DIR "/scenes/vgroove.json";
// R = 8, an 8^2 height map, 1 spp: a run is mostly process start and the writes.
const std::vector<std::string> kTiny{"--set", "btf.resolution=8", "--set", "height.size=8",
                                     "--set", "btf.spp=1"};

// Same: a file or folder byte for byte as the uninterrupted first run wrote it (the writer is
// deterministic). Zip: a complete archive of that run's size and entry count (entries carry
// their files' times, so the bytes differ from run to run).
enum class Kind { Package, Raw, Json, Png, Same, Zip };
struct Output {
    fs::path path;
    Kind kind;
    fs::path reference = {};  // the first run's output, for Same and Zip
};

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
}

// Starts `args` (argv[0] a path) with stdout and stderr to `log`; `file_limit` > 0 sets
// RLIMIT_FSIZE in the child first.
pid_t start(const std::vector<std::string>& args, const fs::path& log, rlim_t file_limit = 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const std::string log_name = log.string();
    const pid_t pid = fork();
    if (pid == 0) {  // async-signal-safe calls only until exec
        const int fd = open(log_name.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        if (file_limit > 0) {
            const rlimit limit{file_limit, file_limit};
            setrlimit(RLIMIT_FSIZE, &limit);
        }
        execv(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

int finish(pid_t pid) {
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Files in `dir` (recursively) whose names start with '.': core/atomic_file.h's temporaries.
std::vector<std::string> temporaries(const fs::path& dir) {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(dir))
        if (entry.path().filename().string()[0] == '.') found.push_back(entry.path().string());
    return found;
}

// Every file under `root` (itself when a file) by its path relative to `root`, with its bytes.
std::map<std::string, std::string> filesUnder(const fs::path& root) {
    std::map<std::string, std::string> files;
    if (fs::is_regular_file(root)) files[""] = test::readFile(root);
    if (fs::is_directory(root))
        for (const auto& entry : fs::recursive_directory_iterator(root))
            if (entry.is_regular_file())
                files[fs::relative(entry.path(), root).string()] = test::readFile(entry.path());
    return files;
}

// "" when `zip` ends in an end-of-central-directory record (no comment) whose directory
// ends where the record starts, with as many entries as `reference` and of its size.
std::string zipWhole(const fs::path& zip, const fs::path& reference) {
    const std::string bytes = test::readFile(zip), ref = test::readFile(reference);
    if (bytes.size() != ref.size() || bytes.size() < 22)
        return std::to_string(bytes.size()) + " bytes, " + std::to_string(ref.size()) + " whole";
    auto at = [](const std::string& b, size_t offset, int width) {  // little-endian
        uint64_t value = 0;
        for (int i = width - 1; i >= 0; --i) value = value << 8 | uint8_t(b[offset + size_t(i)]);
        return value;
    };
    const size_t end = bytes.size() - 22;
    if (at(bytes, end, 4) != 0x06054b50) return "no end of central directory";
    if (at(bytes, end + 12, 4) + at(bytes, end + 16, 4) != end) return "directory out of place";
    if (at(bytes, end + 10, 2) != at(ref, end + 10, 2)) return "entries missing";
    return "";
}

// "" when `output` is absent or reads back whole, else what is wrong with it.
std::string wholeOrAbsent(const Output& output) {
    if (!fs::exists(output.path)) return "";
    try {
        switch (output.kind) {
            case Kind::Same:
                if (filesUnder(output.path) != filesUnder(output.reference))
                    return output.path.string() + ": not the uninterrupted run's output";
                break;
            case Kind::Zip:
                if (const std::string wrong = zipWhole(output.path, output.reference);
                    !wrong.empty())
                    return output.path.string() + ": " + wrong;
                break;
            case Kind::Package:
                readPackage(output.path);
                break;
            case Kind::Raw:
                readRawBtf(output.path);
                break;
            case Kind::Json: {
                std::ifstream in(output.path);
                if (nlohmann::json::parse(in).is_discarded()) return "unreadable JSON";
                break;
            }
            case Kind::Png:
                readImage(output.path);
                break;
        }
    } catch (const std::exception& e) {
        return output.path.string() + ": " + e.what();
    }
    return "";
}

// Whether every run must start without its outputs: btf-export refuses to write into a
// folder that holds files, while the other writers replace their files.
enum class Fresh { EveryOther, Always };

// Spread: kills at pseudo-random times over the run. Writes: every other kill waits for a new
// temporary and lands up to 0.1 ms after seeing it, for a run whose writes take about a
// millisecond at its very end.
enum class Aim { Spread, Writes };

// Whether `dir` holds a temporary that is not in `before` (one a killed run left stays until
// the next write of its target).
bool newTemporary(const fs::path& dir, const std::vector<std::string>& before) {
    for (const std::string& t : temporaries(dir))
        if (std::find(before.begin(), before.end(), t) == before.end()) return true;
    return false;
}

// Waits until `pid` has made a temporary in `dir` or ended (at most `limit` seconds).
void awaitTemporary(pid_t pid, const fs::path& dir, const std::vector<std::string>& before,
                    double limit) {
    const auto t0 = Clock::now();
    while (!newTemporary(dir, before) &&
           std::chrono::duration<double>(Clock::now() - t0).count() < limit) {
        siginfo_t info{};  // ended: waitid fills it without reaping, so finish() still can
        if (waitid(P_PID, id_t(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid)
            return;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
}

// Kills `args` at `kills` pseudo-random times, every outputs whole or absent after each; then
// one uninterrupted run, which must leave every output whole and no temporary behind.
// Returns how many kills left a new temporary (landed while a file was being written).
int killRepeatedly(const std::vector<std::string>& args, std::vector<Output> outputs,
                   const fs::path& dir, int kills, uint32_t seed, Fresh fresh = Fresh::EveryOther,
                   Aim aim = Aim::Spread) {
    const fs::path log = dir / "log.txt";
    const auto t0 = Clock::now();
    EXPECT_EQ(finish(start(args, log)), 0) << test::readFile(log);
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const fs::path references = dir / "reference";
    for (Output& o : outputs) {
        if (o.kind != Kind::Same && o.kind != Kind::Zip) continue;
        fs::create_directories(references);
        o.reference = references / o.path.filename();
        fs::copy(o.path, o.reference, fs::copy_options::recursive);
    }
    std::mt19937 rng(seed);
    // Most of a run is before its writes, which come last: kills spread over the whole run
    // but weighted toward its end.
    std::uniform_real_distribution<double> when(0.2 * seconds, 1.1 * seconds);
    std::uniform_real_distribution<double> after(0.0, 0.0001);
    int mid_write = 0;
    for (int k = 0; k < kills; ++k) {
        // every other kill hits a first write rather than an overwrite
        if (k % 2 || fresh == Fresh::Always)
            for (const Output& o : outputs) fs::remove_all(o.path);
        const std::vector<std::string> before = temporaries(dir);
        const pid_t pid = start(args, log);
        if (aim == Aim::Writes && k % 2) {
            awaitTemporary(pid, dir, before, 2 * seconds);
            std::this_thread::sleep_for(std::chrono::duration<double>(after(rng)));
        } else {
            std::this_thread::sleep_for(std::chrono::duration<double>(when(rng)));
        }
        kill(pid, SIGKILL);
        finish(pid);
        for (const Output& o : outputs) EXPECT_EQ(wholeOrAbsent(o), "") << "kill " << k;
        if (newTemporary(dir, before)) ++mid_write;
    }
    if (fresh == Fresh::Always)
        for (const Output& o : outputs) fs::remove_all(o.path);
    EXPECT_EQ(finish(start(args, log)), 0) << test::readFile(log);
    for (const Output& o : outputs) {
        EXPECT_TRUE(fs::exists(o.path)) << o.path;
        EXPECT_EQ(wholeOrAbsent(o), "");
    }
    EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
    return mid_write;
}

class KillNine : public testing::Test {
protected:
    void SetUp() override {
        if (!fs::exists(test::binPath("btf-synth"))) GTEST_SKIP() << "btf-synth not built";
        synth_ = test::binPath("btf-synth").string();
    }
    std::string synth_;
};

TEST_F(KillNine, PackageAndStatsAreWholeOrAbsent) {
    const fs::path dir = test::tempDir("package");
    const std::vector<Output> outputs{{dir / "p.btf.exr", Kind::Package},
                                      {dir / "p.stats.json", Kind::Json}};
    const auto args = with(
        {synth_, kPlane, "-o", outputs[0].path.string(), "--stats", outputs[1].path.string(), "-q"},
        kTiny);
    const int mid_write = killRepeatedly(args, outputs, dir, 20, 1);
    RecordProperty("kills_mid_write", mid_write);
}

TEST_F(KillNine, RawBtfIsWholeOrAbsent) {
    const fs::path dir = test::tempDir("raw");
    const std::vector<Output> outputs{{dir / "r.exr", Kind::Raw}};
    const auto args = with({synth_, kPlane, "--raw-out", outputs[0].path.string(), "-q"}, kTiny);
    RecordProperty("kills_mid_write", killRepeatedly(args, outputs, dir, 20, 2));
}

TEST_F(KillNine, MergeIsWholeOrAbsent) {
    const fs::path dir = test::tempDir("merge");
    const fs::path parts = dir / "parts";
    fs::create_directories(parts);
    std::vector<std::string> merge{synth_, "merge", kPlane};
    for (int i = 0; i < 2; ++i) {
        const std::string part = (parts / ("part" + std::to_string(i) + ".exr")).string();
        const auto slice = with(
            {synth_, kPlane, "--views", std::to_string(i) + "/2", "--raw-out", part, "-q"}, kTiny);
        ASSERT_EQ(finish(start(slice, dir / "slice.txt")), 0) << test::readFile(dir / "slice.txt");
        merge.push_back(part);
    }
    const fs::path out = dir / "out";
    fs::create_directories(out);
    const std::vector<Output> outputs{{out / "m.btf.exr", Kind::Package}};
    const auto args = with(with(merge, {"-o", outputs[0].path.string(), "-q"}), kTiny);
    RecordProperty("kills_mid_write", killRepeatedly(args, outputs, out, 20, 3));
}

TEST_F(KillNine, BatchIsWholeOrAbsent) {
    const fs::path dir = test::tempDir("batch");
    const fs::path out = dir / "out";
    const std::vector<Output> outputs{{out / "plane.btf.exr", Kind::Package},
                                      {out / "vgroove.btf.exr", Kind::Package},
                                      {out / "plane.stats.json", Kind::Json},
                                      {out / "batch.json", Kind::Json}};
    const auto args = with({synth_, "batch", kPlane, kGroove, "-o", out.string(), "-q"}, kTiny);
    fs::create_directories(out);
    RecordProperty("kills_mid_write", killRepeatedly(args, outputs, out, 20, 4));
}

TEST_F(KillNine, CheckOutputsAreWholeOrAbsent) {
    if (!fs::exists(test::binPath("btf-check"))) GTEST_SKIP() << "btf-check not built";
    const fs::path dir = test::tempDir("check");
    const std::vector<Output> outputs{{dir / "check.json", Kind::Json},
                                      {dir / "pair_00_v30_45_l60_0.png", Kind::Png}};
    const std::vector<std::string> args{test::binPath("btf-check").string(),
                                        kPlane,
                                        "-o",
                                        dir.string(),
                                        "--size",
                                        "16",
                                        "--pairs",
                                        "30,45:60,0",
                                        "-q"};
    RecordProperty("kills_mid_write", killRepeatedly(args, outputs, dir, 20, 5));
}

// btf-export on a tiny package or raw BTF (81 x 81 images of 8^2 texels): image sets are
// written into a hidden folder beside the output and renamed, zips and Bonn files through
// core/atomic_file.h.
class KillExport : public KillNine {
protected:
    void SetUp() override {
        KillNine::SetUp();
        if (IsSkipped()) return;
        if (!fs::exists(test::binPath("btf-export"))) GTEST_SKIP() << "btf-export not built";
        export_ = test::binPath("btf-export").string();
    }
    // A package (or with `raw` a raw BTF) in `dir`, its path.
    std::string input(const fs::path& dir, bool raw) {
        const fs::path file = dir / (raw ? "in.exr" : "in.btf.exr");
        const auto args =
            with({synth_, kPlane, raw ? "--raw-out" : "-o", file.string(), "-q"}, kTiny);
        EXPECT_EQ(finish(start(args, dir / "input.txt")), 0) << test::readFile(dir / "input.txt");
        return file.string();
    }
    std::string export_;
};

TEST_F(KillExport, UtiaFolderIsWholeOrAbsent) {
    const fs::path dir = test::tempDir("export_utia"), out = dir / "out";
    fs::create_directories(out);
    const std::vector<Output> outputs{{out / "utia", Kind::Same}};
    const std::vector<std::string> args{export_, input(dir, false),        "--format", "utia",
                                        "-o",    outputs[0].path.string(), "-q"};
    RecordProperty("kills_mid_write", killRepeatedly(args, outputs, out, 20, 6, Fresh::Always));
}

TEST_F(KillExport, UtiaZipIsWholeOrAbsent) {
    const fs::path dir = test::tempDir("export_zip"), out = dir / "out";
    fs::create_directories(out);
    const std::vector<Output> outputs{{out / "utia.zip", Kind::Zip}};
    const std::vector<std::string> args{export_, input(dir, true),         "--format", "utia",
                                        "-o",    outputs[0].path.string(), "-q"};
    RecordProperty("kills_mid_write", killRepeatedly(args, outputs, out, 20, 7));
}

TEST_F(KillExport, BonnFileAndStatsAreWholeOrAbsent) {
    const fs::path dir = test::tempDir("export_bonn"), out = dir / "out";
    fs::create_directories(out);
    const std::vector<Output> outputs{{out / "b.btf", Kind::Same}, {out / "b.json", Kind::Json}};
    const std::vector<std::string> args{
        export_,   input(dir, false),        "--format", "bonn", "-o", outputs[0].path.string(),
        "--stats", outputs[1].path.string(), "-q"};
    // The factorization is most of the run and the file is written in its last milliseconds:
    // half the kills aim at the writes, or few would land while a file is open.
    RecordProperty("kills_mid_write",
                   killRepeatedly(args, outputs, out, 20, 8, Fresh::EveryOther, Aim::Writes));
}

// Bytes and modification time of a file, to see that a failed run left it alone.
std::string fingerprint(const fs::path& file) {
    return test::readFile(file) + "@" +
           std::to_string(fs::last_write_time(file).time_since_epoch().count());
}

// A run that cannot write its output: one line on stderr naming it, exit 1, no file under
// the final name when there was none, the earlier file untouched when there was one, and no
// temporary left.
void expectRefusedWrite(const std::vector<std::string>& args, const fs::path& target,
                        const fs::path& dir, rlim_t file_limit) {
    const fs::path log = dir.parent_path() / "refused.txt";  // outside a full disk
    fs::remove(target);
    EXPECT_EQ(finish(start(args, log, file_limit)), 1) << test::readFile(log);
    const std::string err = test::readFile(log);
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find(target.string()), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(target));
    EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
}

TEST_F(KillNine, AFileSizeLimitFailsInOneLineAndKeepsTheEarlierFile) {
    const fs::path dir = test::tempDir("fsize");
    const fs::path package = dir / "p.btf.exr", raw = dir / "r.exr";
    const auto make = with({synth_, kPlane, "-o", package.string(), "-q"}, kTiny);
    const auto make_raw = with({synth_, kPlane, "--raw-out", raw.string(), "-q"}, kTiny);
    // The package is tens of kilobytes, the raw BTF megabytes: 4 KiB stops both part-way.
    const rlim_t limit = 4096;
    expectRefusedWrite(make, package, dir, limit);
    expectRefusedWrite(make_raw, raw, dir, limit);
    // An earlier package stays as it was when a later run cannot write.
    ASSERT_EQ(finish(start(make, dir / "log.txt")), 0) << test::readFile(dir / "log.txt");
    const std::string before = fingerprint(package);
    EXPECT_EQ(finish(start(make, dir / "log.txt", limit)), 1);
    EXPECT_EQ(fingerprint(package), before);
    EXPECT_EQ(wholeOrAbsent({package, Kind::Package}), "");
}

// Unmounts on the way out, whatever the test did.
struct Mount {
    fs::path dir;
    bool mounted = false;
    ~Mount() {
        if (mounted) umount(dir.c_str());
    }
};

TEST_F(KillNine, AFullDiskFailsInOneLineAndKeepsTheEarlierFile) {
    const fs::path dir = test::tempDir("full") / "disk";
    fs::create_directories(dir);
    Mount disk{dir};
    // 256 KiB: room for a package, not for a raw BTF.
    disk.mounted = mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=256k") == 0;
    if (!disk.mounted)
        GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno)
                     << "; needs root and CAP_SYS_ADMIN): the file-size limit test covers the "
                        "same write paths";
    const fs::path package = dir / "p.btf.exr", raw = dir / "r.exr";
    const auto make = with({synth_, kPlane, "-o", package.string(), "-q"}, kTiny);
    ASSERT_EQ(finish(start(make, dir / "log.txt")), 0) << test::readFile(dir / "log.txt");
    const std::string before = fingerprint(package);
    expectRefusedWrite(with({synth_, kPlane, "--raw-out", raw.string(), "-q"}, kTiny), raw, dir, 0);
    EXPECT_EQ(fingerprint(package), before);
    EXPECT_EQ(wholeOrAbsent({package, Kind::Package}), "");
}

// Writes to `file` until the disk is full.
void fillUp(const fs::path& file) {
    const int fd = open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0) << file;
    const std::vector<char> block(4096, 'x');
    while (write(fd, block.data(), block.size()) > 0) {
    }
    close(fd);
}

// --stats on a full disk: a stats file smaller than the stream's buffer fails only when the
// buffer is flushed at close. One line naming the file, exit 1, no file under a new name, the
// earlier one as it was, no temporary, and the package (written before) whole.
TEST_F(KillNine, StatsOnAFullDiskFailInOneLineAndKeepTheEarlierFile) {
    const fs::path dir = test::tempDir("full_stats"), disk_dir = dir / "disk";
    fs::create_directories(disk_dir);
    Mount disk{disk_dir};
    // 64 KiB: room for a stats file of a few kilobytes, then filled up.
    disk.mounted = mount("tmpfs", disk_dir.c_str(), "tmpfs", 0, "size=64k") == 0;
    if (!disk.mounted)
        GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno)
                     << "; needs root and CAP_SYS_ADMIN)";
    const fs::path package = dir / "p.btf.exr", stats = disk_dir / "s.json";
    auto run = [&](const fs::path& target) {
        return with({synth_, kPlane, "-o", package.string(), "--stats", target.string(), "-q"},
                    kTiny);
    };
    ASSERT_EQ(finish(start(run(stats), dir / "log.txt")), 0) << test::readFile(dir / "log.txt");
    const std::string before = fingerprint(stats);
    fillUp(disk_dir / "filler");
    for (const fs::path& target : {stats, disk_dir / "new.json"}) {
        SCOPED_TRACE(target.string());
        const fs::path log = dir / "refused.txt";
        EXPECT_EQ(finish(start(run(target), log)), 1) << test::readFile(log);
        const std::string err = test::readFile(log);
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
        EXPECT_NE(err.find(target.string()), std::string::npos) << err;
        EXPECT_EQ(temporaries(disk_dir), std::vector<std::string>{});
        EXPECT_EQ(wholeOrAbsent({package, Kind::Package}), "");
    }
    EXPECT_EQ(fingerprint(stats), before);
    EXPECT_FALSE(fs::exists(disk_dir / "new.json"));
}

}  // namespace
}  // namespace btf
