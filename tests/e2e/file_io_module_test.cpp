// btf-synth's file I/O module (synth/file_io.h): a package run never loads OpenImageIO (the
// package is written with OpenEXR's library), a run that reads or writes a raw BTF loads it
// at its start, errors thrown inside the module reach the user as one line, and a missing,
// foreign or stale module stops such a run before any work, naming what is wrong.
#include "core/package.h"
#include "synth/file_io.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

using namespace btf;
namespace fs = std::filesystem;

namespace {

// A small default-scene run: stones at R 16, 1 spp.
std::string smallRun(const fs::path& synth) {
    return synth.string() + " " + test::sourcePath("scenes/stones.json").string() +
           " --set btf.resolution=16 --set btf.spp=1 ";
}

// btf-synth alone in a fresh folder, beside `module` (none when empty) named as the module.
fs::path synthBeside(const std::string& dir_name, const fs::path& module) {
    const fs::path dir = test::tempDir(dir_name);
    fs::copy_file(test::binPath("btf-synth"), dir / "btf-synth");
    if (!module.empty()) fs::copy_file(module, dir / kFileIoModuleName);
    return dir;
}

size_t lineCount(const std::string& text) {
    size_t n = 0;
    for (char c : text) n += c == '\n';
    return n + (!text.empty() && text.back() != '\n');
}

// A run through the module from `dir`'s btf-synth: one error line naming `expected`, exit 1,
// nothing written, and no progress before it (the trace's progress lines would come first).
void expectRefusedBeforeWork(const fs::path& dir, const std::string& expected) {
    std::string log;
    const fs::path raw = dir / "raw.exr", package = dir / "x.btf.exr";
    const int status = test::runCommand(
        smallRun(dir / "btf-synth") + "--raw-out " + raw.string() + " -o " + package.string(),
        &log);
    EXPECT_EQ(status, 1) << log;
    EXPECT_EQ(lineCount(log), 1u) << "progress before the error, or more than one line:\n" << log;
    EXPECT_NE(log.find(expected), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(raw));
    EXPECT_FALSE(fs::exists(package));
}

}  // namespace

TEST(FileIoModule, APackageRunNeverLoadsOpenImageIO) {
    const fs::path dir = test::tempDir("file_io_package");
    const fs::path synth = test::binPath("btf-synth");
    const fs::path package = dir / "small.btf.exr";
    std::string log;
    // LD_DEBUG=files names every shared object as the dynamic linker loads it.
    ASSERT_EQ(
        test::runCommand("LD_DEBUG=files " + smallRun(synth) + "-v -o " + package.string(), &log),
        0)
        << log;
    EXPECT_NE(log.find("file=libembree3"), std::string::npos) << "LD_DEBUG printed nothing?\n"
                                                              << log;
    EXPECT_NE(log.find("file=libOpenEXR"), std::string::npos) << log;
    EXPECT_EQ(log.find("libOpenImageIO"), std::string::npos) << log;
    EXPECT_EQ(log.find(kFileIoModuleName), std::string::npos) << log;
    // The package OpenEXR's library wrote reads back whole through OpenImageIO (this test
    // links the reader).
    const Package p = readPackage(package);
    EXPECT_EQ(p.info.resolution, 16);
    EXPECT_FALSE(p.eigen.empty());
}

TEST(FileIoModule, ARawBtfRunLoadsTheModuleBeforeTracing) {
    const fs::path dir = test::tempDir("file_io_raw");
    std::string log;
    ASSERT_EQ(test::runCommand("LD_DEBUG=files " + smallRun(test::binPath("btf-synth")) +
                                   "-v --raw-out " + (dir / "raw.exr").string(),
                               &log),
              0)
        << log;
    const size_t loaded = log.find("file=libOpenImageIO");
    const size_t traced = log.find("btf-synth: traced ");
    ASSERT_NE(loaded, std::string::npos) << log;
    ASSERT_NE(traced, std::string::npos) << log;
    EXPECT_LT(loaded, traced) << "the module was loaded after the trace";
    EXPECT_NE(log.find("file I/O: loaded "), std::string::npos) << log;
    EXPECT_TRUE(fs::exists(dir / "raw.exr"));
}

TEST(FileIoModule, AnErrorInsideTheModuleIsOneLine) {
    const fs::path dir = test::tempDir("file_io_error");
    const fs::path broken = dir / "broken.exr";
    {
        const std::string bytes = "not an EXR file at all";
        FILE* f = std::fopen(broken.c_str(), "wb");
        ASSERT_NE(f, nullptr);
        std::fwrite(bytes.data(), 1, bytes.size(), f);
        std::fclose(f);
    }
    std::string log;
    const int status = test::runCommand(smallRun(test::binPath("btf-synth")) + "-q --from-raw " +
                                            broken.string() + " -o " + (dir / "x.btf.exr").string(),
                                        &log);
    EXPECT_EQ(status, 1) << log;
    EXPECT_EQ(lineCount(log), 1u) << log;
    EXPECT_NE(log.find("broken.exr"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "x.btf.exr"));
}

TEST(FileIoModule, AMissingModuleStopsTheRunBeforeAnyWork) {
    const fs::path dir = synthBeside("file_io_missing", {});
    expectRefusedBeforeWork(dir, std::string(kFileIoModuleName) + " is missing");
    // The folders it looked in, as /proc/self/exe resolves them.
    std::string log;
    test::runCommand(smallRun(dir / "btf-synth") + "-o " + (dir / "y.btf.exr").string(), &log);
    EXPECT_NE(log.find(fs::weakly_canonical(dir).string()), std::string::npos) << log;
}

TEST(FileIoModule, AForeignOrStaleModuleIsRefusedBeforeAnyWork) {
    // A shared object without the entry point (tests/e2e/fake_file_io_module.cpp).
    expectRefusedBeforeWork(synthBeside("file_io_foreign", test::binPath("libforeign_file_io.so")),
                            "not btf-synth's module");
    // A module from another build: the entry's table says another ABI.
    expectRefusedBeforeWork(synthBeside("file_io_stale", test::binPath("libstale_file_io.so")),
                            "is from another build than btf-synth");
}
