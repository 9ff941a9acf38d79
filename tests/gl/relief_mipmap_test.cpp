// TextureFilter::Mipmap of the relief renderer (relief_common.glsl sampleColour): at one
// texel per pixel or closer it must read what the texelFetch path reads (same texel
// convention, no half-texel shift), and far away it must approach the texture's average,
// which the unfiltered path does not.
//
// The surface is a flat Lambert plane (depth 0) under a light along the normal, so a pixel's
// radiance is albedo / pi exactly and only the texture lookup differs between the paths. The
// albedo is a one-texel checkerboard: any offset of the coordinates by half a texel, or a
// flipped row order, changes a close-up by a large fraction of the checker's contrast.
#include "core/error.h"
#include "core/math.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "tests/gl/test_package.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace btf {
namespace {

constexpr int kTexels = 64;
constexpr float kDark = 0.1f, kBright = 0.9f;

// An even number of texels: mirrored rows (v flipped) swap the checker's colours too.
float albedo(int x, int y) {
    return (x + y) % 2 ? kBright : kDark;
}

Package checkerPackage(bool tiled) {
    test::TestPackageOptions o;
    o.tiled = tiled;
    Package p = test::makeTestPackage(o);
    // The plane h = 0 (relief_common.glsl traceSurface's depth-0 case): every ray hits at
    // its own (u, v), whatever the relief map holds.
    p.info.depth = 0.0f;
    p.info.specular_model = SpecularModel::None;
    p.ambient = Image(1, 1, 3, 0.0f);
    p.diffuse = Image(kTexels, kTexels, 4, 0.0f);
    for (int y = 0; y < kTexels; ++y)
        for (int x = 0; x < kTexels; ++x)
            for (int c = 0; c < 3; ++c) p.diffuse.at(x, y, c) = albedo(x, y);
    return p;
}

double meanAlbedo() {
    double sum = 0;
    for (int y = 0; y < kTexels; ++y)
        for (int x = 0; x < kTexels; ++x) sum += albedo(x, y);
    return sum / double(kTexels * kTexels);
}

Image render(HeadlessRenderer& r, int size, TextureFilter filter) {
    ViewSpec view;
    view.rectified = true;
    view.width = view.height = size;
    RenderSettings s;
    s.mode = RenderMode::Relief;
    s.light = {0.0f, 0.0f, 1.0f};
    s.light_intensity = 1.0f;
    s.texture_filter = filter;
    return r.render(makeCamera(r.textures().info(), view), s);
}

class ReliefMipmap : public ::testing::TestWithParam<bool> {};

TEST_P(ReliefMipmap, CloseUpEqualsTheUnfilteredPath) {
    HeadlessRenderer r(checkerPackage(GetParam()));
    // 4 pixels per texel: magnification, so GL reads level 0 bilinearly
    const Image none = render(r, 4 * kTexels, TextureFilter::None);
    const Image mip = render(r, 4 * kTexels, TextureFilter::Mipmap);
    double max_diff = 0;
    for (size_t t = 0; t < none.texelCount(); ++t) {
        ASSERT_EQ(none.data[t * 4 + 3], 1.0f);
        ASSERT_EQ(mip.data[t * 4 + 3], 1.0f);
        for (int c = 0; c < 3; ++c)
            max_diff =
                std::max(max_diff, double(std::abs(mip.data[t * 4 + c] - none.data[t * 4 + c])));
    }
    // GL may quantize bilinear weights to 8 bits of sub-texel precision: up to 1/256 of the
    // checker's contrast (radiance = albedo / pi). Half a texel off would be ~contrast / 2.
    const double contrast = double(kBright - kDark) / kPi;
    EXPECT_LT(max_diff, contrast / 256.0);
}

TEST_P(ReliefMipmap, FarAwayApproachesTheTextureAverage) {
    HeadlessRenderer r(checkerPackage(GetParam()));
    // 4 x 4 pixels over 64 texels: 16 texels per pixel, levels 3 and 4, whose texels (8 and
    // 16 texel blocks) each hold the checker's average exactly, as any blend of them does
    const Image mip = render(r, 4, TextureFilter::Mipmap);
    const Image none = render(r, 4, TextureFilter::None);
    const double average = meanAlbedo() / kPi;
    double mip_worst = 0, none_worst = 0;
    for (size_t t = 0; t < mip.texelCount(); ++t) {
        mip_worst = std::max(mip_worst, std::abs(double(mip.data[t * 4]) - average));
        none_worst = std::max(none_worst, std::abs(double(none.data[t * 4]) - average));
    }
    // float rounding of the box filters and the blend (values of order 0.2)
    EXPECT_LT(mip_worst, 1e-5);
    // The unfiltered path point-samples the checker: far from the average (the test's power).
    EXPECT_GT(none_worst, 0.2 * double(kBright - kDark) / kPi);
}

INSTANTIATE_TEST_SUITE_P(TiledAndNot, ReliefMipmap, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) {
                             return p.param ? std::string("Tiled") : std::string("Bounded");
                         });

TEST(ReliefMipmapSettings, ParseAndName) {
    EXPECT_EQ(parseTextureFilter("none"), TextureFilter::None);
    EXPECT_EQ(parseTextureFilter("mipmap"), TextureFilter::Mipmap);
    EXPECT_STREQ(toString(TextureFilter::Mipmap), "mipmap");
    EXPECT_THROW(parseTextureFilter("linear"), Error);
}

}  // namespace
}  // namespace btf
