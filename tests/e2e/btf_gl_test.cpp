// The GL BTF renderer on a package the synthesizer made (trace -> stage 2 -> NAME.btf.exr ->
// readPackage): at lod 0 with nearest interpolation in the rectified framing it reproduces
// the package's own reconstruction (core/package.h reconstructImage) pixel for pixel, its
// silhouettes (relief stepping) cover what the raw BTF's mask covers.
#include "btf_gl_pair.h"
#include "core/directions.h"
#include "core/package.h"
#include "core/scene.h"
#include "gl_compare.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "synth/stage2.h"
#include "synth/trace.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <memory>

namespace btf {
namespace {

struct Synthesized {
    Scene scene;
    RawBtf raw;
    Package package;
};

// Small stones (32^2 heights, 16^2 images, 1 sample per pixel at its centre): walls,
// Oren-Nayar + Cook-Torrance, shadows. About a second of tracing and compression.
const Synthesized& stones() {
    static const Synthesized s = [] {
        Synthesized r;
        r.scene = loadScene(test::sourcePath("scenes/stones.json"),
                            {"btf.spp=1", "height.size=32", "btf.resolution=16"});
        TraceOptions options;
        options.progress = false;
        r.raw = traceBtf(r.scene, options);
        const auto file = test::tempDir("btf_gl") / "stones.btf.exr";
        Stage2Options stage2;
        stage2.measure_errors = false;
        runStage2(r.raw, r.scene, file, stage2);
        r.package = readPackage(file);
        return r;
    }();
    return s;
}

Image rawImage(const RawBtf& raw, int view, int light) {
    const int r = raw.resolution;
    Image image(r, r, 4);
    for (size_t p = 0; p < raw.pixelCount(); ++p) {
        for (int c = 0; c < 3; ++c) image.data[p * 4 + c] = raw.image(view, light)[p * 3 + c];
        image.data[p * 4 + 3] = raw.viewMask(view)[p];
    }
    return image;
}

TEST(BtfGl, SynthesizedPackageReproducesItsReconstructionAndTheRawBtf) {
    const Synthesized& s = stones();
    HeadlessRenderer gl(s.package);
    const int r = s.package.info.resolution;
    for (int view : {0, 4, 15, 30, 50, 66})
        for (int light : {0, 8, 27, 45, 70}) {
            const Direction v = direction(view), l = direction(light);
            const Image image = test::renderBtfPair(gl, v, l, r);
            test::expectCoveredPixelsMatch(
                image, reconstructImage(s.package, view, light, 0),
                "view " + std::to_string(view) + " light " + std::to_string(light));
            const test::ImageComparison c =
                test::compareImages(image, rawImage(s.raw, view, light));
            // Information only: the compression's own error at this tiny size (the GL image
            // equals the package's reconstruction, checked above).
            std::printf("view %d light %d: BTF (nearest, lod 0) vs raw BTF: %s\n", view, light,
                        c.text().c_str());
            // Relief silhouettes against the tracer's mask (1 sample per pixel): the same
            // surface, so all but the odd pixel on a silhouette edge agree (the 99.5%).
            if (v.theta < radians(80.0f)) {
                EXPECT_GE(c.agreement(), 0.995) << c.text();
            }
        }
}

}  // namespace
}  // namespace btf
