// CPU-side properties of the shared GLSL (core/shared_glsl.h) that both builds rely on; the
// GLSL build is compared with these functions in tests/gl/shared_glsl_gl_test.cpp.
#include "core/shared_glsl.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace btf {
namespace {

// Texture::sample and the shaders' texelFetch index with gridCell's result unchecked: every
// coordinate, non-finite and huge ones included, must give texels inside the texture and
// weights in [0, 1].
TEST(SharedGlsl, GridCellStaysInsideTheTexture) {
    std::mt19937 rng(31);
    std::uniform_real_distribution<float> wide(-3.0f, 4.0f);
    const float inf = std::numeric_limits<float>::infinity();
    const float specials[] = {0.0f,  -0.0f,        1.0f,   std::nextafter(1.0f, 0.0f),
                              1e30f, -1e30f,       1e-40f, inf,
                              -inf,  std::nanf("")};
    const int sizes[][2] = {{1, 1}, {1, 4}, {2, 2}, {5, 3}, {4096, 7}};
    for (const auto& size : sizes) {
        for (int n = 0; n < 4000; ++n) {
            const float u = n < 100 ? specials[n % 10] : wide(rng);
            const float v = n < 100 ? specials[n / 10] : wide(rng);
            for (const bool tiled : {false, true}) {
                glm::ivec2 i0, i1;
                glm::vec2 f;
                glsl::gridCell(glm::vec2(u, v), glm::ivec2(size[0], size[1]), tiled, i0, i1, f);
                for (const glm::ivec2& i : {i0, i1}) {
                    ASSERT_TRUE(i.x >= 0 && i.x < size[0] && i.y >= 0 && i.y < size[1])
                        << u << ", " << v << " tiled " << tiled;
                }
                ASSERT_TRUE(f.x >= 0.0f && f.x <= 1.0f && f.y >= 0.0f && f.y <= 1.0f)
                    << u << ", " << v << " tiled " << tiled;
            }
        }
    }
}

// At a sample's own position (README, Conventions -> Surface) the blend returns that texel:
// its weight is exactly 1 or its neighbours' exactly 0. Sizes whose positions are exact
// floats (i / 4, j / 2), so that only gridCell's own arithmetic is tested.
TEST(SharedGlsl, GridCellHitsTexelPositionsExactly) {
    for (const bool tiled : {false, true}) {
        const int w = tiled ? 4 : 5, h = tiled ? 2 : 3;
        for (int j = 0; j < h; ++j) {
            for (int i = 0; i < w; ++i) {
                const float u = float(i) / float(tiled ? w : w - 1);
                const float v = 1.0f - float(j) / float(tiled ? h : h - 1);
                glm::ivec2 i0, i1;
                glm::vec2 f;
                glsl::gridCell(glm::vec2(u, v), glm::ivec2(w, h), tiled, i0, i1, f);
                const glm::ivec2 texel(f.x == 1.0f ? i1.x : i0.x, f.y == 1.0f ? i1.y : i0.y);
                EXPECT_EQ(texel, glm::ivec2(i, j)) << "tiled " << tiled;
                EXPECT_TRUE(f.x == 0.0f || f.x == 1.0f) << i << ", " << j;
                EXPECT_TRUE(f.y == 0.0f || f.y == 1.0f) << i << ", " << j;
                // the blend reproduces the corner value exactly
                const float value =
                    glsl::gridBlend(i0.x == texel.x && i0.y == texel.y ? 3.0f : 0.0f,
                                    i1.x == texel.x && i0.y == texel.y ? 3.0f : 0.0f,
                                    i0.x == texel.x && i1.y == texel.y ? 3.0f : 0.0f,
                                    i1.x == texel.x && i1.y == texel.y ? 3.0f : 0.0f, f);
                EXPECT_EQ(value, 3.0f) << i << ", " << j << " tiled " << tiled;
            }
        }
    }
}

// The relief stepping guard: a ray is stepped only when it descends, is finite and falls by
// at least 1e-12 of its length.
TEST(SharedGlsl, SteppableRayRefusesLevelAndNonFiniteRays) {
    const glm::vec3 entry(0.5f, 0.5f, 0.1f);
    const float inf = std::numeric_limits<float>::infinity();
    EXPECT_TRUE(glsl::steppableRay(entry, {0.3f, 0.0f, -1.0f}));
    EXPECT_TRUE(glsl::steppableRay(entry, {1.0f, 0.0f, -1e-11f}));
    EXPECT_FALSE(glsl::steppableRay(entry, {1.0f, 0.0f, -1e-13f}));
    EXPECT_FALSE(glsl::steppableRay(entry, {1.0f, 0.0f, 0.0f}));
    EXPECT_FALSE(glsl::steppableRay(entry, {0.0f, 0.0f, 1.0f}));
    EXPECT_FALSE(glsl::steppableRay(entry, {std::nanf(""), 0.0f, -1.0f}));
    EXPECT_FALSE(glsl::steppableRay(entry, {0.0f, 0.0f, -inf}));
    EXPECT_FALSE(glsl::steppableRay({inf, 0.5f, 0.1f}, {0.0f, 0.0f, -1.0f}));
}

}  // namespace
}  // namespace btf
