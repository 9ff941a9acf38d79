// The memory model (synth/memory_model.h) counts with the scene's direction set: the raw BTF,
// stage 2's matrices and the horizon table grow with the set's count, the rest does not.
#include "synth/memory_model.h"
#include "core/image.h"
#include "core/package.h"
#include "core/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace btf {
namespace {

namespace fs = std::filesystem;

MemoryEstimate estimate(const char* directions) {
    return estimatePeakMemory(loadScene(
        test::sourcePath("scenes/stones.json"),
        {"btf.resolution=64", "height.size=64", std::string("btf.directions=") + directions}));
}

TEST(MemoryModel, CountsTheScenesDirectionSet) {
    const MemoryEstimate thesis = estimate("ecke2012-81"), ubo = estimate("ubo2014-151");
    const double n81 = 81.0, n151 = 151.0;
    // n^2 RGB images plus n coverage planes of R^2 floats each.
    const double raw_ratio = (n151 * n151 * 3 + n151) / (n81 * n81 * 3 + n81);
    EXPECT_DOUBLE_EQ(double(ubo.raw_btf) / double(thesis.raw_btf), raw_ratio);
    EXPECT_EQ(thesis.raw_btf, uint64_t(81 * 81 * 3 + 81) * 64 * 64 * sizeof(float));
    // Stage 2's matrices have n^2 columns; the relief map beside them does not grow.
    EXPECT_GT(double(ubo.stage2) / double(thesis.stage2), 3.0);
    // The horizon table (stones: shadows on, not tiled) is 2 bits per sample and light of the
    // set, and its walk bounds a float per 16 samples and light.
    const uint64_t samples = 64 * 64;
    EXPECT_EQ(ubo.trace - thesis.trace,
              samples * ((151 + 3) / 4 - (81 + 3) / 4) + samples / 16 * (151 - 81) * 4);
    EXPECT_EQ(ubo.libraries, thesis.libraries);
    EXPECT_EQ(ubo.scene, thesis.scene);
    // At R 64 the raw BTF, not the end's file I/O, is the peak for both sets.
    EXPECT_GT(thesis.raw_btf + thesis.trace, thesis.write);
    EXPECT_GT(ubo.peak, thesis.peak);
}

// Stage 2 builds level 0 in the raw BTF's memory, so beside the raw BTF it holds one
// channel's coarser levels (R 16: levels 16, 8, 4, so 8^2 + 4^2 rows); the error pass keeps the raw BTF
// whole and holds level 0 and level 1 instead (16^2 + 8^2 rows). n^2 floats a row.
TEST(MemoryModel, Stage2HoldsTheCoarserLevelsOrWithTheErrorPassLevelsZeroAndOne) {
    const Scene scene =
        loadScene(test::sourcePath("scenes/stones.json"), {"btf.resolution=16", "height.size=64"});
    const MemoryEstimate lean = estimatePeakMemory(scene), kept = estimatePeakMemory(scene, true);
    const uint64_t row = 81 * 81 * sizeof(float), relief = 64 * 64 * 16;
    ASSERT_EQ(pyramidLevelSizes(16), (std::vector<int>{16, 8, 4}));
    // The relief map is built beside the PCA, its build's scratch included.
    EXPECT_EQ(lean.stage2, (64 + 16) * row + 4 * relief);
    EXPECT_EQ(kept.stage2, (256 + 64) * row + 4 * relief);
    EXPECT_EQ(kept.raw_btf, lean.raw_btf);
    // The error pass keeps the raw BTF whole until the package is written.
    EXPECT_EQ(kept.peak, kept.libraries + kept.scene + kept.raw_btf +
                             std::max({kept.trace, kept.stage2, kept.write}));
    EXPECT_EQ(lean.peak,
              lean.libraries + lean.scene +
                  std::max(lean.raw_btf + std::max(lean.trace, lean.stage2), lean.write));
    // At R 16 the raw BTF (19 MiB) is small: the end, with OpenImageIO loaded, is the peak.
    EXPECT_GT(lean.write, lean.raw_btf + std::max(lean.trace, lean.stage2));
}

// The file I/O module's libraries count where the run loads them: asked for (--raw-out and
// the like), or because a slot of the scene names a file, which its loading reads.
TEST(MemoryModel, CountsTheFileIoModuleWhereTheRunLoadsIt) {
    const fs::path dir = test::tempDir("memory-model-file");
    writeImage(dir / "albedo.png", Image(64, 64, 4, 0.5f));
    const std::vector<std::string> small{"btf.resolution=16", "height.size=64"};
    const Scene plain = loadScene(test::sourcePath("scenes/stones.json"), small);
    std::vector<std::string> textured = small;
    textured.push_back("diffuse.map={\"file\":\"" + (dir / "albedo.png").string() + "\"}");
    const Scene named = loadScene(test::sourcePath("scenes/stones.json"), textured);
    const MemoryEstimate lean = estimatePeakMemory(plain);
    const MemoryEstimate asked = estimatePeakMemory(plain, false, true);
    EXPECT_GT(asked.libraries, lean.libraries);
    EXPECT_EQ(asked.peak - lean.peak, asked.libraries - lean.libraries);
    EXPECT_EQ(estimatePeakMemory(named).libraries, asked.libraries);
}

}  // namespace
}  // namespace btf
