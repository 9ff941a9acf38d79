// Hostile scenes (README, "Hardening"): a texture slot naming a FIFO, a folder or the scene
// itself, JSON nested past the limit or larger than a scene file may be, an image header
// claiming 2^31 texels, a path that is not UTF-8, and a scene whose run needs more memory
// than --max-memory: each one line, before any large allocation or any work.
#include "core/error.h"
#include "core/image.h"
#include "core/scene.h"
#include "synth/cli.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>

namespace btf {
namespace {

namespace fs = std::filesystem;

std::string sceneWith(const std::string& height) {
    return "{\"version\": 1, \"height\": " + height + "}";
}

std::string loadError(const fs::path& file) {
    return test::errorOf([&] { loadScene(file); });
}

TEST(HostileScenes, SlotsNamingAFifoAFolderOrTheSceneAreOneLine) {
    const fs::path dir = test::tempDir("slots");
    ASSERT_EQ(mkfifo((dir / "fifo.png").c_str(), 0600), 0);
    fs::create_directories(dir / "folder.png");
    for (const char* name : {"fifo.png", "folder.png", "self.json"}) {
        SCOPED_TRACE(name);
        std::ofstream(dir / "self.json") << sceneWith(std::string("{\"file\": \"") + name + "\"}");
        const std::string message = loadError(dir / "self.json");  // a FIFO would block here
        EXPECT_NE(message, "");
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
        EXPECT_NE(message.find(name), std::string::npos) << message;
    }
}

TEST(HostileScenes, DeepOrHugeJsonIsOneLine) {
    const fs::path dir = test::tempDir("json");
    std::ofstream(dir / "deep.json")
        << sceneWith(std::string(100000, '[') + std::string(100000, ']'));
    const std::string deep = loadError(dir / "deep.json");
    EXPECT_NE(deep.find("nested deeper than 64 levels"), std::string::npos) << deep;
    // --set values are JSON too: refused the same way, not taken as a string.
    const std::string deep_set = test::errorOf([&] {
        loadScene(test::sourcePath("scenes/plane.json"), {"depth=" + std::string(1000, '[')});
    });
    EXPECT_NE(deep_set.find("nested deeper"), std::string::npos) << deep_set;
    {
        std::ofstream huge(dir / "huge.json");
        huge << "{\"version\": 1, \"name\": \"" << std::string(size_t(17) << 20, 'x') << "\"}";
    }
    const std::string huge = loadError(dir / "huge.json");
    EXPECT_NE(huge.find("at most 16 MiB"), std::string::npos) << huge;
    std::ofstream(dir / "overflow.json") << "{\"version\": 1, \"depth\": 99e9999}";
    EXPECT_NE(loadError(dir / "overflow.json").find("invalid JSON"), std::string::npos);
}

TEST(HostileScenes, AnImageClaimingTwoToThe31TexelsIsRefusedBeforeAllocating) {
    const fs::path dir = test::tempDir("huge_image");
    // A binary PPM header: 65536 x 32768 = 2^31 texels, 6 GiB of RGB bytes, in a tiny file.
    std::ofstream(dir / "huge.ppm", std::ios::binary) << "P6\n65536 32768\n255\n"
                                                      << "abc";
    const std::string side = test::errorOf([&] { readImage(dir / "huge.ppm"); });
    EXPECT_NE(side.find("sides must be in [1, 16384]"), std::string::npos) << side;
    // Sides within the limit, but 768 MiB of texels in a file of a few bytes.
    std::ofstream(dir / "big.ppm", std::ios::binary) << "P6\n16384 16384\n255\n"
                                                     << "abc";
    const std::string size = test::errorOf([&] { readImage(dir / "big.ppm"); });
    EXPECT_NE(size.find("more than the file's size can hold"), std::string::npos) << size;
}

TEST(HostileScenes, APathThatIsNotUtf8IsOneLine) {
    const fs::path dir = test::tempDir("utf8") / "\xff\xfe";
    fs::create_directories(dir);
    writeImage(dir / "t.png", Image(4, 4, 1, 0.5f));
    std::ofstream(dir / "scene.json") << sceneWith("{\"file\": \"t.png\"}");
    testing::internal::CaptureStderr();
    const int status = runSynth({(dir / "scene.json").string(), "-o", (dir / "p.btf.exr").string(),
                                 "--set", "btf.resolution=8", "--set", "btf.spp=1", "-q"});
    const std::string err = testing::internal::GetCapturedStderr();
    // Either it runs (the path is only bytes to the file system) or it says why in one line.
    EXPECT_TRUE(status == 0 || (status == 1 && std::count(err.begin(), err.end(), '\n') == 1))
        << status << ": " << err;
}

TEST(HostileScenes, MoreMemoryThanAllowedIsRefusedBeforeAnyWork) {
    testing::internal::CaptureStderr();
    // R = 4096: the raw BTF alone would be 1.3 TB.
    const int status = runSynth({test::sourcePath("scenes/plane.json").string(), "-o",
                                 (test::tempDir("memory") / "p.btf.exr").string(), "--set",
                                 "btf.resolution=4096", "--max-memory", "1G"});
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(status, 1) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find("--max-memory"), std::string::npos) << err;
}

}  // namespace
}  // namespace btf
