// btf-view --headless as a command: its output image, --stats, and the one-line errors for a
// missing or corrupt package, too old a GL version and bad flags (the window's own errors:
// viewer_test.cpp).
#include "core/directions.h"
#include "core/image.h"
#include "core/math.h"
#include "core/package.h"
#include "test_package.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace btf {
namespace {

namespace fs = std::filesystem;

struct Files {
    fs::path dir, package;
};

const Files& files() {
    static const Files f = [] {
        Files r;
        r.dir = test::tempDir("view_cli");
        r.package = r.dir / "test.btf.exr";
        writePackage(r.package, test::makeTestPackage());
        return r;
    }();
    return f;
}

// `environment`: VAR=VALUE assignments put before the command.
std::string view(const std::string& arguments, int* status, const std::string& environment = "") {
    std::string output;
    *status = test::runCommand(
        environment + " " + test::binPath("btf-view").string() + " " + arguments, &output);
    return output;
}

// Failure: non-zero exit, exactly one line naming the problem, no output file.
void expectOneLineError(const std::string& arguments, const std::string& needle,
                        const std::string& environment = "") {
    const fs::path out = files().dir / "error.png";
    fs::remove(out);
    int status = 0;
    const std::string output = view(arguments + " -o " + out.string(), &status, environment);
    EXPECT_NE(status, 0) << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
    EXPECT_NE(output.find(needle), std::string::npos) << output;
    EXPECT_FALSE(fs::exists(out));
}

TEST(ViewCli, RectifiedNearestAtLod0WritesThePackagesReconstruction) {
    const fs::path out = files().dir / "rectified.exr", stats = files().dir / "stats.json";
    int status = 0;
    // view (34, 60) is direction 9 (ring 2, 12 steps of 30 degrees), light (17, 0) is 1
    const std::string output =
        view(files().package.string() + " --headless -o " + out.string() +
                 " --mode btf --interp nearest --lod 0 --rectified --view 34,60 --light 17,0 "
                 "--frames 3 --stats " +
                 stats.string(),
             &status);
    ASSERT_EQ(status, 0) << output;
    const Package package = readPackage(files().package);
    const Image image = readImage(out);
    const Image reference = reconstructImage(package, 9, 1, 0);
    ASSERT_EQ(image.width, package.info.resolution);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            for (int c = 0; c < 3; ++c)
                // float sums in another order (btf_renderer_test's tolerance)
                ASSERT_NEAR(image.at(x, y, c), reference.at(x, y, c), 2e-5f) << x << "," << y;
    std::ifstream in(stats);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["timing"]["frames"], 3);
    EXPECT_GT(j["timing"]["mean_ms"].get<double>(), 0.0);
    size_t total = 0;
    for (const auto& [name, bytes] : packagePartBytes(package)) total += bytes;
    EXPECT_EQ(j["gpu_memory"]["total_bytes"].get<size_t>(), total);
    EXPECT_EQ(j["coverage"].get<double>(), 1.0);  // tiled: every pixel
}

TEST(ViewCli, EnvironmentFlags) {
    const fs::path out = files().dir / "sky.exr", png = files().dir / "sky.png",
                   stats = files().dir / "sky.json";
    int status = 0;
    const std::string flags = files().package.string() +
                              " --headless --mode btf --environment sky --sun 30,90 --turbidity 4 "
                              "--env-rotation 20 --no-light --view 20,0 --size 32x32";
    std::string output =
        view(flags + " -o " + out.string() + " --stats " + stats.string(), &status);
    ASSERT_EQ(status, 0) << output;
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(stats));
    EXPECT_EQ(j.at("environment").at("map"), "sky");
    EXPECT_FALSE(j.at("environment").at("directional_light").get<bool>());
    EXPECT_GT(j.at("environment").at("fold_ms").get<double>(), 0.0);
    // the PNG of the same frame is its sRGB encoding (8 bits: half a step, and rounding)
    output = view(flags + " -o " + png.string(), &status);
    ASSERT_EQ(status, 0) << output;
    const Image linear = readImage(out), encoded = readImage(png);
    for (size_t t = 0; t < linear.texelCount(); t += 7)
        EXPECT_NEAR(encoded.data[t * 4], srgbEncode(linear.data[t * 4]), 0.501f / 255.0f);
    expectOneLineError(files().package.string() + " --headless --no-light",
                       "--no-light needs --environment");
    expectOneLineError(files().package.string() + " --headless --environment missing.exr",
                       "--environment missing.exr: light.environment.file");
    expectOneLineError(files().package.string() + " --headless --environment sky --turbidity 20",
                       "turbidity");
}

// A package without a surface (btf:surface "none": imported from images without --height)
// renders BTF mode: mixed, the default, falls back with one line saying why, and gives the
// image --mode btf gives; --mode relief is one error line.
TEST(ViewCli, PackageWithoutSurfaceRendersBtfMode) {
    Package flat = test::makeTestPackage();
    flat.info.surface = false;
    const fs::path package = files().dir / "no_surface.btf.exr";
    writePackage(package, flat);
    ASSERT_FALSE(readPackage(package).info.surface);
    ASSERT_TRUE(readPackage(files().package).info.surface);  // absent: a surface

    const std::string why =
        "relief is unavailable: the package has no surface (imported from images without "
        "--height)";
    const std::string flags =
        package.string() + " --headless --rectified --view 34,60 --light 17,0";
    const fs::path mixed = files().dir / "no_surface_mixed.exr",
                   btf = files().dir / "no_surface_btf.exr";
    int status = 0;
    std::string output = view(flags + " -o " + mixed.string(), &status);
    ASSERT_EQ(status, 0) << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
    EXPECT_NE(output.find(why + "; rendering BTF mode"), std::string::npos) << output;
    output = view(flags + " --mode btf -o " + btf.string(), &status);
    ASSERT_EQ(status, 0) << output;
    EXPECT_EQ(output.find(why), std::string::npos) << output;
    EXPECT_EQ(readImage(mixed).data, readImage(btf).data);
    expectOneLineError(package.string() + " --headless --mode relief", "--mode relief: " + why);
}

TEST(ViewCli, MissingPackage) {
    expectOneLineError((files().dir / "nothing.btf.exr").string() + " --headless",
                       "nothing.btf.exr");
}

TEST(ViewCli, CorruptPackage) {
    const fs::path corrupt = files().dir / "corrupt.btf.exr";
    const std::string bytes = test::readFile(files().package);
    std::ofstream(corrupt, std::ios::binary) << bytes.substr(0, bytes.size() / 3);
    expectOneLineError(corrupt.string() + " --headless", "corrupt.btf.exr");
}

TEST(ViewCli, TooOldGl) {
    // Mesa reports the version it is told to: a 3.3 driver cannot give a 4.5 core context.
    expectOneLineError(files().package.string() + " --headless", "OpenGL 4.5 core not available",
                       "MESA_GL_VERSION_OVERRIDE=3.3");
}

TEST(ViewCli, BadFlags) {
    expectOneLineError(files().package.string() + " --headless --mode foo", "--mode");
    expectOneLineError(files().package.string() + " --headless --view 95,0", "--view");
    expectOneLineError(files().package.string() + " --headless --size 0x5", "--size");
    expectOneLineError(files().package.string() + " --headless --frames -2", "--frames");
}

}  // namespace
}  // namespace btf
