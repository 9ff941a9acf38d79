// Mask-aware filter pyramids (synth/pyramid.h, thesis 3.3.1 and 3.4).
#include "synth/pyramid.h"
#include "core/package.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace btf;

TEST(Pyramid, LevelSizes) {
    EXPECT_EQ(pyramidLevelSizes(64), (std::vector<int>{64, 32, 16, 8, 4}));  // thesis 3.3.1
    EXPECT_EQ(pyramidLevelSizes(128), (std::vector<int>{128, 64, 32, 16, 8, 4}));
    EXPECT_EQ(pyramidLevelSizes(48), (std::vector<int>{48, 24, 12, 6, 3}));
    EXPECT_EQ(pyramidLevelSizes(33), (std::vector<int>{33, 17, 9, 5, 3}));
    EXPECT_EQ(pyramidLevelSizes(5), (std::vector<int>{5, 3}));
    EXPECT_EQ(pyramidLevelSizes(4), (std::vector<int>{4}));
    EXPECT_EQ(pyramidLevelSizes(1), (std::vector<int>{1}));
    EXPECT_TRUE(pyramidLevelSizes(0).empty());
    const PyramidShape shape = pyramidShape(64);
    EXPECT_EQ(shape.total, size_t(64 * 64 + 32 * 32 + 16 * 16 + 8 * 8 + 4 * 4));
    EXPECT_EQ(shape.offset(2), size_t(64 * 64 + 32 * 32));
}

namespace {

struct Case {
    std::vector<float> image, mask;
};

// Random values and a mask with fractional coverage, isolated holes and a large empty corner
// (as a rectified view leaves), so some blocks of every level are empty.
Case randomCase(int r, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> value(-0.5f, 1.5f), unit(0.0f, 1.0f);
    Case c;
    c.image.resize(size_t(r) * r);
    c.mask.resize(size_t(r) * r);
    for (int y = 0; y < r; ++y)
        for (int x = 0; x < r; ++x) {
            const size_t i = size_t(y) * r + x;
            c.image[i] = value(rng);
            const bool corner = x + y < r / 2;
            const float u = unit(rng);
            c.mask[i] = corner || u < 0.1f ? 0.0f : (u < 0.3f ? u : 1.0f);
            if (c.mask[i] == 0.0f) c.image[i] = 0.0f;  // empty pixels are black in the raw BTF
        }
    return c;
}

}  // namespace

TEST(Pyramid, ReconstructionIsExactOnCoveredPixels) {
    for (int r : {64, 33, 6, 4, 1}) {
        const PyramidShape shape = pyramidShape(r);
        const Case c = randomCase(r, unsigned(r));
        std::vector<float> coverage(shape.total), levels(shape.total), scratch(shape.total);
        buildCoveragePyramid(shape, c.mask.data(), coverage.data());
        for (BorderMode border :
             {BorderMode::None, BorderMode::Black, BorderMode::Average, BorderMode::Impute}) {
            buildFilterPyramid(shape, c.image.data(), coverage.data(), border, levels.data(),
                               scratch.data());
            std::vector<float> out(size_t(r) * r), tmp(size_t(r) * r);
            reconstructPyramidLevel(shape, levels.data(), 0, out.data(), tmp.data());
            for (size_t i = 0; i < out.size(); ++i) {
                // Border none reconstructs every pixel; the others the covered ones. Each
                // level adds one float rounding of values below 2: 1e-6 covers 6 levels.
                if (border == BorderMode::None || c.mask[i] > 0.0f) {
                    ASSERT_NEAR(out[i], c.image[i], 1e-6f) << "r " << r << " pixel " << i;
                }
            }
        }
    }
}

TEST(Pyramid, MaskedBoxFilterAveragesOnlyCoveredPixels) {
    // 4 x 4 image -> Gaussian 4 x 4 only; use 8 x 8 so that level 1 (4 x 4) is the Gaussian.
    const int r = 8;
    const PyramidShape shape = pyramidShape(r);
    ASSERT_EQ(shape.levels(), 2);
    std::vector<float> image(64, 0.0f), mask(64, 0.0f);
    // Block (0, 0): one covered pixel of value 0.8 with coverage 1.
    image[0] = 0.8f;
    mask[0] = 1.0f;
    // Block (1, 0): two pixels, coverage 1 and 0.5, values 1 and 0.4 -> weighted mean 0.8.
    image[2] = 1.0f;
    mask[2] = 1.0f;
    image[3] = 0.4f;
    mask[3] = 0.5f;
    // Block (2, 0) stays empty.
    std::vector<float> coverage(shape.total), levels(shape.total), scratch(shape.total);
    buildCoveragePyramid(shape, mask.data(), coverage.data());
    const float* c1 = coverage.data() + shape.offset(1);
    EXPECT_FLOAT_EQ(c1[0], 0.25f);   // one of four pixels covered
    EXPECT_FLOAT_EQ(c1[1], 0.375f);  // (1 + 0.5) / 4
    EXPECT_EQ(c1[2], 0.0f);          // an empty block stays empty

    buildFilterPyramid(shape, image.data(), coverage.data(), BorderMode::Black, levels.data(),
                       scratch.data());
    const float* g = levels.data() + shape.offset(1);  // the Gaussian level
    EXPECT_FLOAT_EQ(g[0], 0.8f);
    EXPECT_FLOAT_EQ(g[1], 0.8f);
    EXPECT_EQ(g[2], 0.0f);  // black fill
    // Laplacian of the covered pixels: value minus parent.
    EXPECT_NEAR(levels[2], 0.2f, 1e-7f);
    EXPECT_NEAR(levels[3], -0.4f, 1e-7f);
    EXPECT_EQ(levels[1], 0.0f);  // empty pixel of level 0 -> black

    // Average: empty pixels of a level take the coverage-weighted mean of its covered ones.
    buildFilterPyramid(shape, image.data(), coverage.data(), BorderMode::Average, levels.data(),
                       scratch.data());
    const double mean_g = (0.25 * 0.8 + 0.375 * 0.8) / (0.25 + 0.375);
    EXPECT_NEAR(g[2], float(mean_g), 1e-6f);
    EXPECT_NEAR(g[15], float(mean_g), 1e-6f);
    const double mean_l0 = (1.0 * 0.0 + 1.0 * 0.2 + 0.5 * -0.4) / 2.5;  // pixels 0, 2, 3
    EXPECT_NEAR(levels[1], float(mean_l0), 1e-6f);

    // None: the unmasked box filter over the black image.
    buildFilterPyramid(shape, image.data(), coverage.data(), BorderMode::None, levels.data(),
                       scratch.data());
    EXPECT_FLOAT_EQ(g[0], 0.2f);  // (0.8 + 0 + 0 + 0) / 4
    EXPECT_FLOAT_EQ(g[1], (1.0f + 0.4f) / 4.0f);
    EXPECT_FLOAT_EQ(levels[1], -0.2f);  // 0 - 0.2: no fill in mode none
}

TEST(Pyramid, LaplacianOfConstantImageIsZero) {
    const int r = 32;
    const PyramidShape shape = pyramidShape(r);
    const Case c = randomCase(r, 9);
    std::vector<float> image(size_t(r) * r, 0.37f);
    std::vector<float> coverage(shape.total), levels(shape.total), scratch(shape.total);
    buildCoveragePyramid(shape, c.mask.data(), coverage.data());
    buildFilterPyramid(shape, image.data(), coverage.data(), BorderMode::Average, levels.data(),
                       scratch.data());
    const int last = shape.levels() - 1;
    for (int k = 0; k < last; ++k)
        for (size_t i = 0; i < shape.pixels(k); ++i)
            ASSERT_NEAR(levels[shape.offset(k) + i], 0.0f, 1e-7f);  // one rounding of 0.37
    for (size_t i = 0; i < shape.pixels(last); ++i)
        ASSERT_NEAR(levels[shape.offset(last) + i], 0.37f, 1e-7f);
}

// A tiled surface's images are one period of it (core/projection.h tiledProjection). The
// 2 x 2 blocks of an even side never straddle the border, so the pyramid of a power-of-two
// periodic image is periodic itself: rolling the image by a multiple of 2^(L-1) pixels (one
// texel of the coarsest level) rolls every level by the matching number of texels, exactly
// (the same values are summed in the same order), the Laplacian levels included.
TEST(Pyramid, PeriodicImageKeepsItsPeriodOnEveryLevel) {
    const int r = 32;
    const PyramidShape shape = pyramidShape(r);  // 32, 16, 8, 4
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> value(0.0f, 1.0f);
    std::vector<float> image(shape.pixels(0)), mask(shape.pixels(0), 1.0f);
    for (float& v : image) v = value(rng);
    const int last = shape.levels() - 1, sx = 8 * 1, sy = 8 * 3;  // level-3 texels of 8 px
    std::vector<float> rolled(image.size());
    for (int y = 0; y < r; ++y)
        for (int x = 0; x < r; ++x)
            rolled[size_t(y) * r + x] = image[size_t((y + sy) % r) * r + (x + sx) % r];
    std::vector<float> coverage(shape.total), a(shape.total), b(shape.total), scratch(shape.total);
    buildCoveragePyramid(shape, mask.data(), coverage.data());
    buildFilterPyramid(shape, image.data(), coverage.data(), BorderMode::Average, a.data(),
                       scratch.data());
    buildFilterPyramid(shape, rolled.data(), coverage.data(), BorderMode::Average, b.data(),
                       scratch.data());
    for (int k = 0; k <= last; ++k) {
        const int s = shape.sizes[k], dx = sx >> k, dy = sy >> k;
        for (int y = 0; y < s; ++y)
            for (int x = 0; x < s; ++x)
                ASSERT_EQ(b[shape.offset(k) + size_t(y) * s + x],
                          a[shape.offset(k) + size_t((y + dy) % s) * s + (x + dx) % s])
                    << "level " << k << " texel " << x << "," << y;
    }
}

// The level-matrix builds write some levels at a time (levels 1..L-1, then level 0): a
// level's values must be those of the whole pyramid, bit for bit, and levels outside the range
// must stay untouched.
TEST(Pyramid, ALevelRangeGivesTheWholePyramidsValues) {
    const int r = 24;  // levels 24, 12, 6, 3
    const PyramidShape shape = pyramidShape(r);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> value(0.0f, 1.0f);
    std::vector<float> image(shape.pixels(0)), mask(shape.pixels(0));
    for (float& v : image) v = value(rng);
    for (float& m : mask) m = value(rng) < 0.3f ? 0.0f : value(rng);
    std::vector<float> coverage(shape.total), whole(shape.total), scratch(shape.total);
    buildCoveragePyramid(shape, mask.data(), coverage.data());
    buildFilterPyramid(shape, image.data(), coverage.data(), BorderMode::Average, whole.data(),
                       scratch.data());
    const int last = shape.levels() - 1;
    for (const auto& [first, to] : {std::pair{1, last}, std::pair{0, 0}, std::pair{2, 2}}) {
        std::vector<float> part(shape.total, -5.0f);
        buildFilterPyramid(shape, image.data(), coverage.data(), BorderMode::Average, part.data(),
                           scratch.data(), to, first);
        for (int k = 0; k <= last; ++k)
            for (size_t i = 0; i < shape.pixels(k); ++i) {
                const float want = k >= first && k <= to ? whole[shape.offset(k) + i] : -5.0f;
                ASSERT_EQ(part[shape.offset(k) + i], want)
                    << "levels " << first << "-" << to << ", level " << k << " texel " << i;
            }
    }
}

// An odd side cannot stay periodic: its last block holds one column (the missing one is
// weighted 0, never wrapped to column 0, which would count that pixel twice), so that texel
// averages fewer pixels than the others. Pinned here so a change to it is deliberate.
TEST(Pyramid, OddSideLastBlockIsNarrowNotWrapped) {
    const int r = 5;  // levels 5, 3
    const PyramidShape shape = pyramidShape(r);
    std::vector<float> image(shape.pixels(0)), mask(shape.pixels(0), 1.0f);
    for (int y = 0; y < r; ++y)
        for (int x = 0; x < r; ++x) image[size_t(y) * r + x] = float(x);
    std::vector<float> coverage(shape.total), out(shape.total), scratch(shape.total);
    buildCoveragePyramid(shape, mask.data(), coverage.data());
    buildFilterPyramid(shape, image.data(), coverage.data(), BorderMode::Average, out.data(),
                       scratch.data());
    const float* g1 = out.data() + shape.offset(1);  // the Gaussian level
    EXPECT_EQ(g1[0], 0.5f);                          // columns 0, 1
    EXPECT_EQ(g1[2], 4.0f);                          // column 4 alone, not (4 + 0) / 2
}
