// Atomic text writes (core/atomic_file.h writeTextAtomic): the content lands whole, an
// overwrite leaves no tail of the old file, no temporary stays behind, and a failed write
// leaves the target as it was with a one-line error naming the file.
#include "core/atomic_file.h"

#include "test_util.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

namespace btf {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> filesIn(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir))
        names.push_back(entry.path().filename().string());
    return names;
}

TEST(AtomicFile, WritesTheTextAndLeavesNoTemporary) {
    const fs::path dir = test::tempDir("text");
    const std::string first =
        "{\n  \"a\": 1,\n  \"long\": \"" + std::string(10000, 'x') + "\"\n}\n";
    writeTextAtomic(dir / "out.json", first);
    EXPECT_EQ(test::readFile(dir / "out.json"), first);

    // A shorter text replaces the file whole: no tail of the first one survives.
    writeTextAtomic(dir / "out.json", "{}\n");
    EXPECT_EQ(test::readFile(dir / "out.json"), "{}\n");
    EXPECT_EQ(filesIn(dir), std::vector<std::string>{"out.json"}) << "temporary left behind";
}

TEST(AtomicFile, MissingFolderIsOneLineNamingTheFile) {
    const fs::path dir = test::tempDir("missing");
    const std::string message =
        test::errorOf([&] { writeTextAtomic(dir / "no" / "out.json", "{}\n"); });
    EXPECT_NE(message.find("out.json"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    EXPECT_TRUE(filesIn(dir).empty());
}

TEST(AtomicFile, FailedWriteLeavesTheOldFileIntact) {
    const fs::path dir = test::tempDir("intact");
    // A name near the 255-byte limit of a file name: the target (253 bytes) fits, but its
    // temporary ".NAME.tmp-PID-TAG.ext" (at least 9 bytes longer) cannot be created, so the
    // write fails before the rename (file permissions would not do: tests may run as root).
    const fs::path target = dir / (std::string(248, 'n') + ".json");
    {
        std::ofstream old(target);
        old << "old\n";
    }
    ASSERT_EQ(test::readFile(target), "old\n");
    const std::string message = test::errorOf([&] { writeTextAtomic(target, "new\n"); });
    EXPECT_NE(message.find("cannot write"), std::string::npos) << message;
    EXPECT_EQ(test::readFile(target), "old\n");
    EXPECT_EQ(filesIn(dir).size(), 1u) << "temporary left behind";
}

TEST(AtomicFile, OutputFolderMustExist) {
    const fs::path dir = test::tempDir("folder");
    EXPECT_EQ(test::errorOf([&] { requireOutputFolder(dir / "out.exr", "-o"); }), "");
    EXPECT_EQ(test::errorOf([&] { requireOutputFolder("out.exr", "-o"); }), "");  // the cwd
    const fs::path missing = dir / "missing" / "out.exr";
    EXPECT_EQ(test::errorOf([&] { requireOutputFolder(missing, "--stats"); }),
              "--stats " + missing.string() + ": folder " + (dir / "missing").string() +
                  " does not exist");
}

// temporaryPathFor(target) as the writer `pid` on this host would have named it.
fs::path temporaryOf(const fs::path& target, pid_t pid) {
    const std::string name = temporaryPathFor(target).filename().string();
    const std::string own = "-" + std::to_string(getpid()) + "-";
    const size_t at = name.rfind(own);
    EXPECT_NE(at, std::string::npos) << name;
    return target.parent_path() /
           (name.substr(0, at) + "-" + std::to_string(pid) + "-" + name.substr(at + own.size()));
}

// What a writer killed with SIGKILL leaves: a temporary file, a temporary folder with files
// in it (btf-export's image sets), or a library's temporary beside our temporary (libzip
// writes "NAME.zip.XXXXXX"). The next write of the same target removes them; a live writer's
// temporary and another target's stay.
TEST(AtomicFile, TemporariesOfAGoneWriterAreRemovedFilesAndFolders) {
    const fs::path dir = test::tempDir("stale");
    const pid_t gone = fork();
    if (gone == 0) _exit(0);
    ASSERT_GT(gone, 0);
    waitpid(gone, nullptr, 0);
    const fs::path target = dir / "out.json", set = dir / "set.zip";
    const fs::path stale_file = temporaryOf(target, gone), stale_folder = temporaryOf(set, gone);
    const fs::path live = temporaryPathFor(target), other = temporaryOf(dir / "other.json", gone);
    for (const fs::path& file : {stale_file, live, other}) std::ofstream(file) << "partial";
    fs::create_directories(stale_folder / "tv000_pv000");
    std::ofstream(stale_folder / "tv000_pv000" / "a.png") << "partial";
    const fs::path stale_library = temporaryOf(set, gone).string() + ".Xa4b9c";
    std::ofstream(stale_library) << "partial";

    writeTextAtomic(target, "{}\n");
    EXPECT_FALSE(fs::exists(stale_file));
    EXPECT_EQ(removeStaleTemporaries(set), 2);
    EXPECT_FALSE(fs::exists(stale_folder));
    EXPECT_FALSE(fs::exists(stale_library));
    std::vector<std::string> left = filesIn(dir),
                             kept{"out.json", live.filename().string(), other.filename().string()};
    std::sort(left.begin(), left.end());
    std::sort(kept.begin(), kept.end());
    EXPECT_EQ(left, kept);
}

}  // namespace
}  // namespace btf
