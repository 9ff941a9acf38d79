// RGB <-> YCbCr (core/ycbcr.h, shaders/ycbcr.glsl, synth/color.h).
#include "synth/color.h"
#include "core/ycbcr.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace btf;

TEST(Color, MatrixIsBt601FullRange) {
    // ITU-R BT.601 full-range coefficients as published (Y, Cb, Cr rows of R, G, B weights),
    // to the 6 decimals they are usually given with; 1e-6 is that rounding.
    const float expected[3][3] = {
        {0.299f, 0.587f, 0.114f}, {-0.168736f, -0.331264f, 0.5f}, {0.5f, -0.418688f, -0.081312f}};
    const glm::mat3 m = rgbToYCbCrMatrix();  // glm: m[column][row]
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) EXPECT_NEAR(m[col][row], expected[row][col], 1e-6f);
    // Inverse as published: R = Y + 1.402 Cr, G = Y - 0.344136 Cb - 0.714136 Cr, B = Y + 1.772 Cb.
    const glm::mat3 inv = ycbcrToRgbMatrix();
    EXPECT_NEAR(inv[2][0], 1.402f, 1e-5f);
    EXPECT_NEAR(inv[1][1], -0.344136f, 1e-5f);
    EXPECT_NEAR(inv[2][1], -0.714136f, 1e-5f);
    EXPECT_NEAR(inv[1][2], 1.772f, 1e-5f);
}

TEST(Color, RoundTripAndMatrixAgree) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> value(-1.0f, 3.0f);
    const glm::mat3 m = rgbToYCbCrMatrix();
    for (int i = 0; i < 100000; ++i) {
        const glm::vec3 rgb(value(rng), value(rng), value(rng));
        const glm::vec3 ycc = rgbToYCbCr(rgb);
        const glm::vec3 back = ycbcrToRgb(ycc);
        // About ten float operations each way, each rounding by 6e-8 of values up to 3:
        // 2e-6 absolute bounds the accumulated rounding.
        for (int c = 0; c < 3; ++c) {
            ASSERT_NEAR(back[c], rgb[c], 2e-6f);
            ASSERT_NEAR((m * rgb)[c], ycc[c], 2e-6f);
        }
    }
}

TEST(Color, GrayHasExactlyZeroChromaAndBack) {
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> value(0.0f, 10.0f);
    for (int i = 0; i < 100000; ++i) {
        const float g = value(rng);
        const glm::vec3 ycc = rgbToYCbCr(glm::vec3(g));
        // Exact, not approximate: the PCA's "no variance" test relies on true zeros.
        ASSERT_EQ(ycc.y, 0.0f);
        ASSERT_EQ(ycc.z, 0.0f);
        ASSERT_EQ(ycc.x, g);
        const glm::vec3 rgb = ycbcrToRgb(glm::vec3(g, 0.0f, 0.0f));
        ASSERT_EQ(rgb.x, g);
        ASSERT_EQ(rgb.y, g);
        ASSERT_EQ(rgb.z, g);
    }
}

TEST(Color, PlanesMatchTexelConversion) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> value(0.0f, 1.0f);
    std::vector<float> rgb(3 * 257);
    for (float& v : rgb) v = value(rng);
    std::vector<float> ycc(rgb.size()), plane(257), back(rgb.size());
    rgbToYCbCr(rgb.data(), 257, ycc.data());
    std::vector<float> planes(rgb.size());
    rgbToYCbCrPlanes(rgb.data(), 257, planes.data());
    for (int c = 0; c < 3; ++c) {
        rgbToYCbCrPlane(rgb.data(), 257, c, plane.data());
        for (int i = 0; i < 257; ++i) ASSERT_EQ(plane[i], ycc[3 * i + c]);  // same code path
        for (int i = 0; i < 257; ++i) ASSERT_EQ(planes[size_t(c) * 257 + i], plane[i]);
    }
    ycbcrToRgb(ycc.data(), 257, back.data());
    for (size_t i = 0; i < rgb.size(); ++i) ASSERT_NEAR(back[i], rgb[i], 1e-6f);  // as above
    // In place.
    std::vector<float> in_place = rgb;
    rgbToYCbCr(in_place.data(), 257, in_place.data());
    EXPECT_EQ(in_place, ycc);
}
