// bench/eval/filtering.h: the truth's coverage box filter, the error figures, and runFiltering end
// to end on flat planes, where the right answer is known: a uniform plane is the same for
// every method, and a one-texel checker seen from afar is its average, which mipmapping and
// the BTF reach and the unfiltered relief renderer does not.
#include "bench/eval/filtering.h"
#include "core/error.h"
#include "core/image.h"
#include "core/scene.h"
#include "synth/compress.h"
#include "synth/pack.h"
#include "synth/trace.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace btf {
namespace {

namespace fs = std::filesystem;

TEST(Filtering, BoxFilterWeightsRadianceByCoverage) {
    Image fine(2, 2, 4, 0.0f);
    // three covered samples of radiance 1, 2, 3 (one at half coverage) and one empty
    const float values[4][2] = {{1.0f, 1.0f}, {2.0f, 1.0f}, {3.0f, 0.5f}, {9.0f, 0.0f}};
    for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) {
            fine.at(i % 2, i / 2, c) = values[i][0];
            fine.at(i % 2, i / 2, 3) = values[i][1];
        }
    const Image coarse = boxFilterByCoverage(fine, 2);
    ASSERT_EQ(coarse.width, 1);
    // (1 + 2 + 0.5 x 3) / 2.5: the empty sample's 9 must not count
    EXPECT_FLOAT_EQ(coarse.at(0, 0, 0), 4.5f / 2.5f);
    EXPECT_FLOAT_EQ(coarse.at(0, 0, 3), 2.5f / 4.0f);
    EXPECT_THROW(boxFilterByCoverage(Image(3, 2, 4), 2), Error);
    EXPECT_THROW(boxFilterByCoverage(Image(2, 2, 3), 2), Error);
}

TEST(Filtering, ErrorCountsInteriorPixelsAndChargesMissedOnes) {
    Image truth(2, 1, 4, 0.5f), method(2, 1, 4, 0.5f);
    truth.at(0, 0, 3) = 1.0f;   // interior
    truth.at(1, 0, 3) = 0.5f;   // border: only in the premultiplied figure
    method.at(0, 0, 3) = 0.0f;  // the method misses the interior pixel
    method.at(1, 0, 3) = 1.0f;
    const FilterError e = filterError(method, truth);
    EXPECT_EQ(e.interior_pixels, 1);
    EXPECT_EQ(e.interior_missed, 1);
    EXPECT_DOUBLE_EQ(e.mse, 0.25);  // charged its whole radiance 0.5
    EXPECT_EQ(e.covered_pixels, 2);
    // pixel 0: (0 - 0.5)^2; pixel 1: (0.5 - 0.5 x 0.5)^2; mean over 2 pixels
    EXPECT_DOUBLE_EQ(e.mse_premultiplied, (0.25 + 0.0625) / 2.0);
}

// A flat Lambert plane, R = 16 (levels 16, 8, 4), its albedo `albedo` (a texture slot).
Scene planeScene(const nlohmann::json& albedo) {
    nlohmann::json j = {
        {"version", 1},
        {"name", "plane"},
        {"height", {{"generator", "plane"}, {"size", 64}, {"level", 0}}},
        {"depth", 0},
        {"ambient", {{"value", {0, 0, 0}}}},
        {"diffuse", {{"model", "lambert"}, {"map", albedo}}},
        {"specular", {{"model", "none"}}},
        {"shadows", false},
        {"tiled", false},
        {"btf", {{"resolution", 16}, {"spp", 4}, {"components", {16, 4, 4}}, {"seed", 0}}}};
    return sceneFromJson(j, test::tempDir("filtering"));
}

Package packageOf(const Scene& scene) {
    TraceOptions options;
    options.progress = false;
    const RawBtf raw = traceBtf(scene, options);
    return packBtf(compressBtf(raw, scene.btf), scene);
}

FilteringOptions smallOptions() {
    FilteringOptions o;
    o.lods = {1, 2};
    o.pairs = parsePairs("0,0:34,60;25,45:60,200");
    o.truth_scale = 4;
    o.truth_spp = 4;
    o.progress = false;
    return o;
}

TEST(Filtering, UniformPlaneIsTheSameForEveryMethod) {
    const Scene scene = planeScene({{"value", {0.5, 0.4, 0.3, 0}}});
    // a pair of the set first, then one between directions
    FilteringOptions o = smallOptions();
    const FilteringResult r = runFiltering(scene, packageOf(scene), o);
    ASSERT_EQ(r.lods.size(), 2u);
    ASSERT_EQ(r.pairs.size(), 2u);
    for (size_t i = 0; i < r.pairs.size(); ++i)
        for (const FilteringCell& c : r.pairs[i].cells) {
            for (int m = 0; m < kFilterMethodCount; ++m) {
                EXPECT_EQ(c.error[size_t(m)].interior_missed, 0);
                EXPECT_EQ(c.error[size_t(m)].interior_pixels, c.size * c.size);
            }
            // Relief shading of a flat plane is the tracer's (same lighting code, same
            // point): float rounding only.
            EXPECT_LT(c.error[size_t(FilterMethod::ReliefMipmap)].mse, 1e-12);
            EXPECT_LT(c.error[size_t(FilterMethod::ReliefNone)].mse, 1e-12);
            // The BTF of a uniform Lambert plane is rank 1 and compresses exactly; what is
            // left is the direction blend: the index map's texel holding a set direction
            // blends its neighbours slightly (measured 3e-9), and between directions the
            // barycentric blend of cos(theta_l) over 17-degree triangles errs by ~1e-3 of
            // values ~0.1 (measured 5e-7).
            EXPECT_LT(c.error[size_t(FilterMethod::Btf)].mse, i == 0 ? 1e-7 : 1e-5);
        }
}

TEST(Filtering, CheckerFromAfarIsItsAverageForBtfAndMipmapsOnly) {
    // 64 x 64 one-texel checker of albedo 0.1 / 0.9 as a file
    const fs::path dir = test::tempDir("filtering_checker");
    Image checker(64, 64, 3);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) checker.at(x, y, c) = (x + y) % 2 ? 0.9f : 0.1f;
    writeImage(dir / "checker.exr", checker);
    const Scene scene = planeScene({{"file", (dir / "checker.exr").string()}});
    const FilteringResult r = runFiltering(scene, packageOf(scene), smallOptions());
    for (const FilteringSummary& s : r.lods) {
        const double btf = s.mean_mse[size_t(FilterMethod::Btf)];
        const double mip = s.mean_mse[size_t(FilterMethod::ReliefMipmap)];
        const double none = s.mean_mse[size_t(FilterMethod::ReliefNone)];
        // One bilinear sample of the checker per pixel is far from the pixel's average
        // (measured MSE 7e-4 .. 8e-4 at lod 1, 2; the test's power). The mipmaps' trilinear
        // average is the checker's mean up to the pixels' incomplete edge blocks (measured
        // ~1e-6); the BTF's pyramid averages its own 4 stratified samples per R pixel
        // (measured 1e-5 .. 4e-5, sampling noise).
        EXPECT_GT(none, 3e-4) << "lod " << s.lod;
        EXPECT_LT(mip, 0.01 * none) << "lod " << s.lod;
        EXPECT_LT(btf, 0.2 * none) << "lod " << s.lod;
    }
}

}  // namespace
}  // namespace btf
