// Direction sets through the pipeline (README, "Directions"): a scene with btf.directions =
// ubo2003-81 traces, packs and renders on the GL BTF path exactly as its package
// reconstructs; ubo2014-151 traces into a raw BTF of 151 x 151 images whose 13 x 13 mosaic
// file reads back bit for bit.
#include "core/directions.h"
#include "core/package.h"
#include "core/scene.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "synth/raw_io.h"
#include "synth/stage2.h"
#include "synth/trace.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace btf {
namespace {

Scene smallStones(const std::string& set) {
    // 32^2 heights, 16^2 images at their centres: walls, shadows, two lobes; a second or so.
    return loadScene(test::sourcePath("scenes/stones.json"),
                     {"btf.spp=1", "height.size=32", "btf.resolution=16", "btf.directions=" + set});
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

    HeadlessRenderer gl(package);
    const int r = package.info.resolution;
    for (int view : {0, 4, 15, 30, 66})
        for (int light : {0, 8, 45, 70}) {
            const Direction v = set.direction(view), l = set.direction(light);
            ViewSpec spec;
            spec.theta = v.theta;
            spec.phi = v.phi;
            spec.rectified = true;
            spec.width = spec.height = r;
            RenderSettings settings;
            settings.mode = RenderMode::Btf;
            settings.interpolation = Interpolation::Nearest;
            settings.lod = 0.0f;
            settings.light = l.vector();
            const Image image = gl.render(makeCamera(gl.textures().info(), spec), settings);
            const Image reference = reconstructImage(package, view, light, 0);
            double scale = 0.0;
            for (float x : reference.data) scale = std::max(scale, double(std::abs(x)));
            int covered = 0;
            for (int y = 0; y < r; ++y)
                for (int x = 0; x < r; ++x) {
                    if (image.at(x, y, 3) < 0.5f) continue;
                    ++covered;
                    for (int c = 0; c < 3; ++c)
                        // float sums of ~70 terms in another order: ~1e-6 of the values' scale
                        ASSERT_NEAR(image.at(x, y, c), reference.at(x, y, c), 2e-5 * (1.0 + scale))
                            << "view " << view << " light " << light << " pixel " << x << "," << y;
                }
            EXPECT_GT(covered, 0);
        }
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
