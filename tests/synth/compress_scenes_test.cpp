// The compress stage on traced scenes (synth/trace.h -> synth/compress.h), small sizes:
// grayscale scenes have no chroma, and the border modes order as in thesis fig. 5.3.
#include "core/log.h"
#include "core/scene.h"
#include "synth/compress.h"
#include "synth/trace.h"
#include "test_util.h"

#include <gtest/gtest.h>

using namespace btf;

namespace {

RawBtf traced(const std::string& name, int resolution, int height_size) {
    setLogLevel(LogLevel::Quiet);
    const Scene scene = loadScene(test::sourcePath("scenes/" + name + ".json"),
                                  {"btf.resolution=" + std::to_string(resolution),
                                   "height.size=" + std::to_string(height_size), "btf.spp=1"});
    return traceBtf(scene, {false, {}, nullptr});
}

}  // namespace

TEST(CompressScenes, GrayscaleScenesHaveZeroChromaError) {
    // thesis table 5.4: Text and Anisotropic have Cb = Cr = 0 error (grayscale surfaces).
    for (const char* name : {"text", "anisotropic"}) {
        const RawBtf raw = traced(name, 16, 64);
        CompressStats stats;
        BtfSettings settings;
        settings.components = {8, 2, 2};
        const CompressedBtf btf = compressBtf(raw, settings, &stats);
        EXPECT_EQ(stats.image_mse[1], 0.0) << name;
        EXPECT_EQ(stats.image_mse[2], 0.0) << name;
        EXPECT_GT(stats.image_mse[0], 0.0) << name;  // Y does have something to lose
        for (int k = 0; k < btf.levelCount(); ++k) {
            EXPECT_EQ(btf.levels[k][1].components(), 0) << name << " level " << k;
            EXPECT_EQ(btf.levels[k][2].components(), 0) << name << " level " << k;
        }
    }
}

TEST(CompressScenes, BorderModesOnStonesOrderAsInTheThesis) {
    // thesis fig. 5.3 (Stones, 8/2/2): NoBorder 0.00497, Black 0.0039, Average 0.00388,
    // 2PCA 0.00389, 3PCA 0.00389 (RGB MSE).
    const RawBtf raw = traced("stones", 32, 128);
    const BorderMode modes[] = {BorderMode::None, BorderMode::Black, BorderMode::Average,
                                BorderMode::Impute};
    double mse[4];
    for (int m = 0; m < 4; ++m) {
        BtfSettings settings;
        settings.components = {8, 2, 2};
        settings.border = modes[m];
        settings.impute_passes = 2;
        CompressStats stats;
        compressBtf(raw, settings, &stats);
        mse[m] = stats.rgb_mse;
    }
    EXPECT_LT(mse[1], mse[0]);  // black below none
    EXPECT_LT(mse[2], mse[0]);  // average below none
    // Imputation is not worse than average. It minimises the error over all entries, filled
    // ones included, so on covered pixels it need not gain; 1% is the spread of the thesis's
    // own black/average/2PCA/3PCA figures (0.0039 .. 0.00388).
    EXPECT_LE(mse[3], mse[2] * 1.01);
}
