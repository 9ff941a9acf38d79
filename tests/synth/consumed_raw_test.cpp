// Stage 2 in the raw BTF's own memory (synth/level_matrix.h ConsumedRaw, synth/compress.h
// compressConsumingRaw, synth/stage2.h runStage2Consuming): exact, so every comparison here
// is bit for bit against the path that keeps the raw BTF whole.
#include "core/error.h"
#include "core/log.h"
#include "synth/compress.h"
#include "synth/level_matrix.h"
#include "synth/pyramid.h"
#include "synth/synthetic_btf.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

using namespace btf;

namespace {

bool sameBits(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
    if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
    return std::memcmp(a.data(), b.data(), size_t(a.size()) * sizeof(float)) == 0;
}

BtfSettings settings(BorderMode border, int impute_passes = 0) {
    BtfSettings s;
    s.components = {4, 2, 2};
    s.border = border;
    s.impute_passes = impute_passes;
    return s;
}

class ConsumedRawTest : public ::testing::TestWithParam<BorderMode> {
protected:
    void SetUp() override { setLogLevel(LogLevel::Quiet); }
};

// Every channel's coarse levels and level 0, taken in turn from the consumed buffer, equal
// buildLevelMatrices on the whole raw BTF; the buffer's live part shrinks by a third per
// channel. R 12 has odd-sized levels (12, 6, 3, 2, 1) and the surface partial coverage.
TEST_P(ConsumedRawTest, LevelMatricesEqualThoseOfTheWholeRawBtf) {
    const RawBtf whole = syntheticSurfaceBtf(12, 0.3f, 7);
    const PyramidShape shape = pyramidShape(whole.resolution);
    const std::vector<float> coverage = viewCoveragePyramids(whole, shape);
    std::vector<std::array<Eigen::MatrixXf, 3>> expected;
    buildLevelMatrices(whole, shape, coverage, GetParam(), 0, shape.levels() - 1,
                       {true, true, true}, expected);
    RawBtf raw = whole;
    ConsumedRaw consumed(raw);
    EXPECT_TRUE(raw.rgb.empty());
    EXPECT_EQ(raw.mask, whole.mask);
    const size_t bytes = whole.rgb.size() * sizeof(float);
    for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(consumed.nextChannel(), c);
        EXPECT_EQ(consumed.liveBytes(), bytes / 3 * size_t(3 - c));
        std::vector<std::array<Eigen::MatrixXf, 3>> coarse;
        consumed.buildLevels(shape, coverage, GetParam(), 1, shape.levels() - 1, coarse);
        for (int k = 1; k < shape.levels(); ++k)
            EXPECT_TRUE(sameBits(coarse[size_t(k) - 1][size_t(c)], expected[size_t(k)][size_t(c)]))
                << "channel " << c << " level " << k;
        const Eigen::MatrixXf level0 = consumed.takeLevel0(shape, coverage, GetParam());
        EXPECT_TRUE(sameBits(level0, expected[0][size_t(c)])) << "channel " << c;
    }
    EXPECT_EQ(consumed.nextChannel(), 3);
    EXPECT_EQ(consumed.liveBytes(), 0u);
    EXPECT_THROW(consumed.takeLevel0(shape, coverage, GetParam()), Error);
}

// The whole stage: eigen-ABRDFs, weights and mean equal compressBtf's, and the consumed raw
// BTF keeps what the package needs beside it (mask, size, directions).
TEST_P(ConsumedRawTest, CompressionEqualsCompressBtf) {
    RawBtf whole = syntheticSurfaceBtf(16, 0.25f, 3);
    // Partly covered level-0 texels too, so that the weighted passes run on every level.
    for (size_t i = 0; i < whole.mask.size(); i += 7)
        if (whole.mask[i] > 0.0f) whole.mask[i] = 0.5f;
    const BtfSettings s = settings(GetParam(), GetParam() == BorderMode::Impute ? 3 : 0);
    const CompressedBtf expected = compressBtf(whole, s);
    RawBtf raw = whole;
    CompressStats stats;
    const CompressedBtf got = compressConsumingRaw(raw, s, &stats);
    EXPECT_TRUE(raw.rgb.empty());
    EXPECT_EQ(raw.resolution, whole.resolution);
    EXPECT_EQ(raw.mask, whole.mask);
    ASSERT_EQ(got.levelCount(), expected.levelCount());
    for (int k = 0; k < got.levelCount(); ++k)
        for (int c = 0; c < 3; ++c) {
            EXPECT_TRUE(sameBits(got.levels[size_t(k)][size_t(c)].eigen,
                                 expected.levels[size_t(k)][size_t(c)].eigen))
                << "level " << k << " channel " << c;
            EXPECT_TRUE(sameBits(got.levels[size_t(k)][size_t(c)].weights,
                                 expected.levels[size_t(k)][size_t(c)].weights))
                << "level " << k << " channel " << c;
        }
    EXPECT_EQ(got.mean, expected.mean);
    // The per-level figures are there; the error pass, which reads the raw BTF, is not.
    EXPECT_EQ(stats.levels.size(), size_t(got.levelCount()) * 3);
    EXPECT_EQ(stats.image_mse[0], 0.0);
}

INSTANTIATE_TEST_SUITE_P(Borders, ConsumedRawTest,
                         ::testing::Values(BorderMode::None, BorderMode::Black, BorderMode::Average,
                                           BorderMode::Impute));

TEST(ConsumedRaw, NonFiniteValueIsRefusedNamingTheImage) {
    setLogLevel(LogLevel::Quiet);
    RawBtf raw = syntheticSurfaceBtf(8, 0.2f, 1);
    raw.image(5, 9)[7] = std::numeric_limits<float>::quiet_NaN();
    try {
        compressConsumingRaw(raw, settings(BorderMode::Average));
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("view 5 light 9"), std::string::npos) << e.what();
    }
}

}  // namespace
