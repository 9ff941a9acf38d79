// btf-synth's file I/O module (synth/file_io.h): OpenImageIO is loaded only when the run first
// touches a file, errors thrown inside the module reach the user as one line, and a missing
// or foreign module stops the run before any work, naming what is wrong.
#include "synth/file_io.h"
#include "test_util.h"

#include <gtest/gtest.h>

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

}  // namespace

TEST(FileIoModule, OpenImageIOLoadsOnlyOnceTheRunWritesItsPackage) {
    const fs::path dir = test::tempDir("file_io_lazy");
    const fs::path synth = test::binPath("btf-synth");
    std::string log;
    // LD_DEBUG=files names every shared object as the dynamic linker loads it.
    ASSERT_EQ(test::runCommand("LD_DEBUG=files " + smallRun(synth) + "--dry-run -q", &log), 0)
        << log;
    EXPECT_NE(log.find("libembree3"), std::string::npos) << "LD_DEBUG printed nothing?\n" << log;
    EXPECT_EQ(log.find("libOpenImageIO"), std::string::npos) << log;
    EXPECT_EQ(log.find(kFileIoModuleName), std::string::npos) << log;

    const fs::path package = dir / "small.btf.exr";
    ASSERT_EQ(
        test::runCommand("LD_DEBUG=files " + smallRun(synth) + "-v -o " + package.string(), &log),
        0)
        << log;
    const size_t loaded = log.find("file=libOpenImageIO");
    const size_t last_compress = log.rfind("compress: level");
    ASSERT_NE(loaded, std::string::npos) << log;
    ASSERT_NE(last_compress, std::string::npos) << log;
    EXPECT_GT(loaded, last_compress) << "OpenImageIO was loaded before stage 2's PCA ended";
    EXPECT_NE(log.find("file I/O: loaded "), std::string::npos) << log;
    // The package the module wrote reads back whole through this test's linked reader.
    const Package p = readPackage(package);
    EXPECT_EQ(p.info.resolution, 16);
    EXPECT_FALSE(p.eigen.empty());
}

TEST(FileIoModule, AnErrorInsideTheModuleIsOneLine) {
    const fs::path dir = test::tempDir("file_io_error");
    const fs::path broken = dir / "broken.exr";
    {
        std::string bytes = "not an EXR file at all";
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
    std::string log;
    const int status =
        test::runCommand(smallRun(dir / "btf-synth") + "-o " + (dir / "x.btf.exr").string(), &log);
    EXPECT_EQ(status, 1) << log;
    EXPECT_EQ(lineCount(log), 1u) << "progress before the error, or more than one line:\n" << log;
    EXPECT_NE(log.find(std::string(kFileIoModuleName) + " is missing"), std::string::npos) << log;
    EXPECT_NE(log.find(dir.lexically_normal().string()), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "x.btf.exr"));
}

TEST(FileIoModule, AForeignOrStaleModuleIsRefused) {
    // A shared object without the entry point (zlib, which every Debian system has).
    {
        const fs::path dir = synthBeside("file_io_foreign", "/lib/x86_64-linux-gnu/libz.so.1");
        std::string log;
        const int status = test::runCommand(
            smallRun(dir / "btf-synth") + "-q -o " + (dir / "x.btf.exr").string(), &log);
        EXPECT_EQ(status, 1) << log;
        EXPECT_EQ(lineCount(log), 1u) << log;
        EXPECT_NE(log.find("not btf-synth's module"), std::string::npos) << log;
        EXPECT_FALSE(fs::exists(dir / "x.btf.exr"));
    }
    // A module from another build: the entry's table says another ABI
    // (tests/e2e/fake_file_io_module.cpp).
    {
        const fs::path dir = synthBeside("file_io_stale", test::binPath("libfake_file_io.so"));
        std::string log;
        const int status = test::runCommand(
            smallRun(dir / "btf-synth") + "-q -o " + (dir / "x.btf.exr").string(), &log);
        EXPECT_EQ(status, 1) << log;
        EXPECT_EQ(lineCount(log), 1u) << log;
        EXPECT_NE(log.find("is from another build than btf-synth"), std::string::npos) << log;
        EXPECT_FALSE(fs::exists(dir / "x.btf.exr"));
    }
}
