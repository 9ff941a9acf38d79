// btf-export end to end (the binary): a package's UTIA EXR set is its reconstruction exactly,
// its Bonn file reads back with the reported error, --stats says what was written; every
// refusal is one "btf-export: " line, exit 1, and nothing written.
#include "core/directions.h"
#include "core/image.h"
#include "core/package.h"
#include "core/scene.h"
#include "core/ycbcr.h"
#include "export/bonn_read.h"
#include "export/image_set.h"
#include "synth/stage2.h"
#include "synth/synthetic_btf.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace btf {
namespace {

constexpr int kR = 8;

// A package of plane.json at R = 8 compressed from a synthetic surface (no tracing).
const std::filesystem::path& packagePath() {
    static const std::filesystem::path path = [] {
        const auto dir = std::filesystem::path(BTF_TEST_TMP) / "export_cli_package";
        std::filesystem::create_directories(dir);
        const Scene scene = loadScene(test::sourcePath("scenes/plane.json"),
                                      {"btf.resolution=8", "btf.components=[4,2,2]"});
        Stage2Options options;
        options.measure_errors = false;
        runStage2(syntheticSurfaceBtf(kR, 0.2f, 3), scene, dir / "plane.btf.exr", options);
        return dir / "plane.btf.exr";
    }();
    return path;
}

int exportCommand(const std::string& args, std::string* output) {
    return test::runCommand(test::binPath("btf-export").string() + " " + args + " -q", output);
}

TEST(ExportCli, PackageUtiaExrIsTheReconstructionExactly) {
    const auto dir = test::tempDir("utia");
    std::string output;
    ASSERT_EQ(exportCommand(packagePath().string() + " --format utia --type exr -o " +
                                (dir / "set").string() + " --stats " + (dir / "s.json").string(),
                            &output),
              0)
        << output;
    const Package package = readPackage(packagePath());
    ImageSetOptions options;
    options.type = ImageFileType::Exr;
    for (auto [view, light] : {std::pair{0, 0}, {12, 70}, {80, 3}}) {
        const Image want = reconstructImage(package, view, light, 0);
        const Image got =
            readImage(dir / "set" /
                      imageSetName(options, {direction(view).theta, direction(view).phi},
                                   {direction(light).theta, direction(light).phi}));
        EXPECT_EQ(got.data, want.data) << view << " " << light;
    }
    const auto stats = nlohmann::json::parse(std::ifstream(dir / "s.json"));
    EXPECT_EQ(stats["files"], kDirectionCount * kDirectionCount);
    EXPECT_EQ(stats["input_kind"], "package");
    EXPECT_TRUE(stats["error"].is_null());
}

// README's formula texel by texel (what reconstructImage did before it batched the weights): the
// oracle the batched path must match bit for bit, as it sums the same terms in the same order.
Image texelByTexel(const Package& package, int view, int light, int finest_level) {
    const PackageInfo& info = package.info;
    const PackageLayout layout = packageLayout(info);
    const int r = info.resolution;
    const glm::vec3 mu = meanValue(package, view, light);
    Image out(r, r, 3);
    for (int y = 0; y < r; ++y) {
        for (int x = 0; x < r; ++x) {
            glm::vec3 ycc = mu;
            for (int k = finest_level; k < info.levels(); ++k)
                for (int c = 0; c < 3; ++c)
                    for (int j = 0; j < info.level_components[k][c]; ++j)
                        ycc[c] += weightValue(package, layout, k, c, j, x >> k, y >> k) *
                                  eigenValue(package, layout, k, c, j, view, light);
            const glm::vec3 rgb = ycbcrToRgb(ycc);
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = rgb[c];
        }
    }
    return out;
}

TEST(ExportCli, BatchedReconstructionIsTheTexelByTexelSumExactly) {
    const Package package = readPackage(packagePath());
    ASSERT_GT(package.info.levels(), 1);  // so the upsampled coarse levels are covered
    for (int finest = 0; finest < package.info.levels(); ++finest) {
        const PackageReconstruction batched(package, finest);
        for (auto [view, light] : {std::pair{0, 0}, {12, 70}, {80, 3}, {45, 45}}) {
            const Image want = texelByTexel(package, view, light, finest);
            EXPECT_EQ(batched.image(view, light).data, want.data) << view << " " << light;
            EXPECT_EQ(reconstructImage(package, view, light, finest).data, want.data);
        }
    }
}

TEST(ExportCli, PackageBonnFileReadsBackWithTheReportedError) {
    const auto dir = test::tempDir("bonn");
    std::string output;
    ASSERT_EQ(
        exportCommand(packagePath().string() + " --format bonn --components 3 -o " +
                          (dir / "plane.btf").string() + " --stats " + (dir / "s.json").string(),
                      &output),
        0)
        << output;
    const BonnBtf btf = readBonnBtf(dir / "plane.btf");
    EXPECT_EQ(btf.width, kR);
    EXPECT_EQ(btf.channels[0].components, 3);
    const auto stats = nlohmann::json::parse(std::ifstream(dir / "s.json"));
    EXPECT_EQ(stats["bytes"], std::filesystem::file_size(dir / "plane.btf"));
    EXPECT_GT(stats["bonn"]["rgb_mse"].get<double>(), 0.0);
}

TEST(ExportCli, RefusalsAreOneLineExitOneAndWriteNothing) {
    const auto dir = test::tempDir("refusals");
    std::ofstream(dir / "text.exr") << "not an image";
    const std::string package = packagePath().string();
    const std::vector<std::pair<std::string, std::string>> cases = {
        {(dir / "missing.exr").string() + " --format utia -o " + (dir / "a").string(),
         "file not found"},
        {(dir / "text.exr").string() + " --format utia -o " + (dir / "a").string(),
         "neither a package nor a raw BTF"},
        {package + " --format tiff -o " + (dir / "a").string(), "--format tiff"},
        {package + " --format utia --type bmp -o " + (dir / "a").string(), "--type bmp"},
        {package + " --format ubo2003 --type exr -o " + (dir / "a").string(), "--type applies"},
        {package + " --format bonn -o " + (dir / "no" / "a.btf").string(), "does not exist"},
        {package + " --format utia -o " + (dir / "no" / "a").string(), "does not exist"},
        {package + " --format bonn --components 0 -o " + (dir / "a.btf").string(),
         "--components 0"},
    };
    for (const auto& [args, what] : cases) {
        std::string output;
        EXPECT_EQ(exportCommand(args, &output), 1) << args;
        EXPECT_EQ(output.rfind("btf-export: ", 0), 0u) << output;
        EXPECT_NE(output.find(what), std::string::npos) << output;
        EXPECT_EQ(output.find('\n'), output.size() - 1) << output;  // one line
    }
    // Only the text file is there: no output, no temporary.
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
    std::string output;
    EXPECT_EQ(exportCommand(package + " -o x", &output), 2);  // --format missing: CLI11's parse
}

}  // namespace
}  // namespace btf
