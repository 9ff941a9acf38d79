// The memory model (synth/memory_model.h) counts with the scene's direction set: the raw BTF,
// stage 2's matrices and the horizon table grow with the set's count, the rest does not.
#include "synth/memory_model.h"
#include "core/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace btf {
namespace {

MemoryEstimate estimate(const char* directions) {
    return estimatePeakMemory(loadScene(
        test::sourcePath("scenes/stones.json"),
        {"btf.resolution=16", "height.size=64", std::string("btf.directions=") + directions}));
}

TEST(MemoryModel, CountsTheScenesDirectionSet) {
    const MemoryEstimate thesis = estimate("ecke2012-81"), ubo = estimate("ubo2014-151");
    const double n81 = 81.0, n151 = 151.0;
    // n^2 RGB images plus n coverage planes of R^2 floats each.
    const double raw_ratio = (n151 * n151 * 3 + n151) / (n81 * n81 * 3 + n81);
    EXPECT_DOUBLE_EQ(double(ubo.raw_btf) / double(thesis.raw_btf), raw_ratio);
    EXPECT_EQ(thesis.raw_btf, uint64_t(81 * 81 * 3 + 81) * 16 * 16 * sizeof(float));
    // Stage 2's matrices have n^2 columns; the relief map beside them does not grow.
    EXPECT_GT(double(ubo.stage2) / double(thesis.stage2), 3.0);
    // The horizon table (stones: shadows on, not tiled) is 2 bits per light of the set.
    const uint64_t samples = 64 * 64;
    EXPECT_EQ(ubo.trace - thesis.trace, samples * ((151 + 3) / 4 - (81 + 3) / 4));
    EXPECT_EQ(ubo.libraries, thesis.libraries);
    EXPECT_EQ(ubo.scene, thesis.scene);
    EXPECT_GT(ubo.peak, thesis.peak);
}

}  // namespace
}  // namespace btf
