// Direction sets through the pipeline (README, "Directions"): a scene with btf.directions =
// ubo2003-81 traces, packs (compact storage) and renders on the GL BTF path exactly as its
// package reconstructs, in both read forms; its compact index maps are the set's own, and the
// package rewrites bit for bit; likewise ubo2014-151's; ubo2014-151 traces into a raw BTF of
// 151 x 151 images whose 13 x 13 mosaic file reads back bit for bit.
#include "btf_gl_pair.h"
#include "core/directions.h"
#include "core/package.h"
#include "core/package_storage.h"
#include "core/scene.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "synth/raw_io.h"
#include "synth/stage2.h"
#include "synth/trace.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace btf {
namespace {

Scene smallStones(const std::string& set) {
    // 32^2 heights, 16^2 images at their centres: walls, shadows, two lobes; a second or so.
    return loadScene(test::sourcePath("scenes/stones.json"),
                     {"btf.spp=1", "height.size=32", "btf.resolution=16", "btf.directions=" + set});
}

// The GL BTF path (nearest, lod 0, rectified) of `uploaded` (the package, or its stored form)
// against the package's own reconstruction.
void expectGlReconstructs(const Package& package, const std::vector<int>& views,
                          const std::vector<int>& lights, const Package* uploaded = nullptr) {
    const DirectionSet set = package.info.directionSet();
    HeadlessRenderer gl(uploaded ? *uploaded : package);
    const int r = package.info.resolution;
    for (int view : views)
        for (int light : lights) {
            const Image image =
                test::renderBtfPair(gl, set.direction(view), set.direction(light), r);
            const int covered = test::expectCoveredPixelsMatch(
                image, reconstructImage(package, view, light, 0),
                "view " + std::to_string(view) + " light " + std::to_string(light));
            EXPECT_GT(covered, 0);
        }
}

bool sameBits(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && a.channels == b.channels &&
           std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0;
}

// A compact package's index maps are its own set's: the indices buildIndexMap gives, the
// weights its weights rounded to 8 bits (largest remainders move one by at most one code)
// with codes summing to 255; the stored form holds the same codes. Then the package written
// again reads back bit for bit.
void expectCompactOfItsSet(const Package& package, const std::filesystem::path& file) {
    const DirectionSet set = package.info.directionSet();
    ASSERT_EQ(package.info.storage, PackageStorage::Compact);
    const Image full = set.buildIndexMap(kIndexMapWidth, kIndexMapHeight);
    ASSERT_EQ(package.index.texelCount(), full.texelCount());
    for (size_t t = 0; t < full.texelCount(); ++t) {
        int sum = 0;
        for (int c = 0; c < 3; ++c) {
            const size_t i = t * 3 + size_t(c);
            ASSERT_EQ(package.index.data[i], full.data[t * 6 + size_t(c)]) << "texel " << t;
            ASSERT_LT(std::abs(package.index_weight.data[i] - full.data[t * 6 + 3 + size_t(c)]),
                      1.0f / 255.0f + 1e-6f)
                << "texel " << t;
            sum += unorm8Code(package.index_weight.data[i]);
        }
        ASSERT_EQ(sum, 255) << "texel " << t;
    }
    const Package stored = readPackage(file, PackageParts::All, PackageForm::Stored);
    const StoredTexels& codes = stored.stored.at("index");
    const StoredTexels& weights = stored.stored.at("index_weight");
    for (size_t i = 0; i < package.index.data.size(); ++i) {
        ASSERT_EQ(float(codes.data[i]), package.index.data[i]) << "index value " << i;
        ASSERT_EQ(unorm8Value(weights.data[i]), package.index_weight.data[i]) << "weight " << i;
    }
    const auto again = file.parent_path() / (set.name() + ".again.btf.exr");
    writePackage(again, package);
    const Package back = readPackage(again);
    EXPECT_EQ(back.info.directionSet(), set);
    EXPECT_EQ(back.info.storage, PackageStorage::Compact);
    for (const auto& [a, b] : {std::pair{&package.eigen, &back.eigen},
                               {&package.weight, &back.weight},
                               {&package.mean, &back.mean},
                               {&package.index, &back.index},
                               {&package.index_weight, &back.index_weight},
                               {&package.projection, &back.projection},
                               {&package.relief, &back.relief},
                               {&package.diffuse, &back.diffuse},
                               {&package.specular, &back.specular}})
        EXPECT_TRUE(sameBits(*a, *b));
}

TEST(DirectionSetsPipeline, Ubo2003PackageRendersItsReconstruction) {
    const Scene scene = smallStones("ubo2003-81");
    ASSERT_EQ(scene.btf.directions, DirectionSet::ubo2003());
    TraceOptions options;
    options.progress = false;
    const RawBtf raw = traceBtf(scene, options);
    ASSERT_EQ(raw.directions, DirectionSet::ubo2003());
    const auto file = test::tempDir("direction_sets") / "ubo2003.btf.exr";
    Stage2Options stage2;
    stage2.measure_errors = false;
    runStage2(raw, scene, file, stage2);
    const Package package = readPackage(file);
    const DirectionSet set = package.info.directionSet();
    ASSERT_EQ(set, DirectionSet::ubo2003());
    EXPECT_EQ(set.name(), "ubo2003-81");
    expectCompactOfItsSet(package, file);
    expectGlReconstructs(package, {0, 4, 15, 30, 66}, {0, 8, 45, 70});
    const Package stored = readPackage(file, PackageParts::All, PackageForm::Stored);
    expectGlReconstructs(package, {4, 66}, {8, 70}, &stored);
}

// Relative RMS error of a package's reconstruction against the traced images of `set`'s
// stones at R = 8, over covered pixels of a few (view, light) pairs; `stored_out`, the
// package read in stored form.
double packedError(const std::string& set, Package* out, Package* stored_out = nullptr) {
    Scene scene = smallStones(set);
    scene.btf.resolution = 8;
    TraceOptions options;
    options.progress = false;
    const RawBtf raw = traceBtf(scene, options);
    const auto file = test::tempDir("direction_sets") / (set + ".btf.exr");
    Stage2Options stage2;
    stage2.measure_errors = false;
    runStage2(raw, scene, file, stage2);
    const Package package = readPackage(file);
    if (set != "ecke2012-81") expectCompactOfItsSet(package, file);
    double error = 0.0, power = 0.0;
    for (int view : {0, 20, 50, 80})
        for (int light : {0, 33, 60, 80}) {
            const Image rec = reconstructImage(package, view, light);
            const float* rgb = raw.image(view, light);
            for (size_t p = 0; p < raw.pixelCount(); ++p) {
                if (raw.viewMask(view)[p] < 1.0f) continue;
                for (int c = 0; c < 3; ++c) {
                    const double d = double(rec.data[p * 3 + size_t(c)]) - rgb[p * 3 + size_t(c)];
                    error += d * d;
                    power += double(rgb[p * 3 + size_t(c)]) * rgb[p * 3 + size_t(c)];
                }
            }
        }
    if (out) *out = package;
    if (stored_out) *stored_out = readPackage(file, PackageParts::All, PackageForm::Stored);
    return std::sqrt(error / power);
}

TEST(DirectionSetsPipeline, Ubo2014PacksAndReconstructs) {
    Package package, stored;
    const double error = packedError("ubo2014-151", &package, &stored);
    ASSERT_EQ(package.info.directionSet(), DirectionSet::ubo2014());
    EXPECT_EQ(package.mean.width, 151);
    EXPECT_EQ(package.projection.height, 151);
    expectGlReconstructs(package, {0, 20, 77, 150}, {0, 33, 100, 150});
    expectGlReconstructs(package, {20, 150}, {33, 150}, &stored);
    const double thesis = packedError("ecke2012-81", nullptr);
    std::printf("relative RMS error at R = 8: ubo2014-151 %.3g, ecke2012-81 %.3g\n", error, thesis);
    // Measured 0.297 against the default set's 0.371 (UBO2014's rings stop at 75 degrees, so
    // fewer grazing images); 1.5 x leaves room, and a layout off by one view or light
    // scrambles the images (an error near 1).
    EXPECT_LT(error, 1.5 * thesis);
}

TEST(DirectionSetsPipeline, Ubo2014TracesAndItsRawFileRoundTrips) {
    Scene scene = smallStones("ubo2014-151");
    scene.btf.resolution = 8;
    TraceOptions options;
    options.progress = false;
    const RawBtf raw = traceBtf(scene, options);
    ASSERT_EQ(raw.count(), 151);
    ASSERT_EQ(raw.rgb.size(), size_t(151) * 151 * 64 * 3);
    EXPECT_EQ(rawMosaicTiles(151), 13);
    const auto file = test::tempDir("direction_sets") / "ubo2014.raw.exr";
    writeRawBtf(file, raw, {scene.json.dump(), 0});
    const RawBtf back = readRawBtf(file);
    EXPECT_EQ(back.directions, DirectionSet::ubo2014());
    EXPECT_EQ(back.rgb, raw.rgb);
    EXPECT_EQ(back.mask, raw.mask);
    // Every view sees the top of the block: some coverage in each.
    for (int v = 0; v < raw.count(); ++v) {
        float sum = 0.0f;
        for (size_t p = 0; p < raw.pixelCount(); ++p) sum += raw.viewMask(v)[p];
        EXPECT_GT(sum, 0.0f) << "view " << v;
    }
}

}  // namespace
}  // namespace btf
