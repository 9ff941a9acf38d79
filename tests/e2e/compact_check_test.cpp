// Compact storage keeps relief mapping and Embree on one surface (README, "Package file"):
// the scene reader rounds the height map to 16 bits before the synthesizer triangulates it,
// and the relief renderer steps through the same rounded heights. A height field of cliffs
// (the objects generator's vertical walls) is where a rounding that reached only one side
// would show first, as coverage disagreements along the walls.
#include "check/check.h"
#include "core/package_storage.h"
#include "core/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace btf {
namespace {

namespace fs = std::filesystem;

TEST(CompactCheck, CliffsAgreeWithEmbreeAfterRounding) {
    const Scene scene = loadScene(test::sourcePath("scenes/objects.json"),
                                  {"btf.storage=compact", "height.size=96"});
    // the heights are unorm16 values, as the package stores them
    for (float h : scene.height.data) ASSERT_EQ(unorm16Value(unorm16Code(h)), h);
    CheckOptions options;
    options.size = 48;
    options.output_dir = test::tempDir("compact_check_objects");
    options.progress = false;
    const CheckResult r = runCheck(scene, defaultPairs(), options);
    for (const PairResult& p : r.pairs) {
        SCOPED_TRACE(p.pair.text());
        // the bound for rounded heights (btf-check's own target is 0.995)
        if (!p.grazing) {
            EXPECT_GE(p.metrics.coverageAgreement(), 0.999);
        }
    }
    EXPECT_GE(r.away_from_grazing.median_psnr, 40.0);
}

}  // namespace
}  // namespace btf
