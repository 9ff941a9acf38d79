// btf-check on curved bases (check/check.h): the GL curved relief renderer (bent rays
// in tangent space, thesis algorithm 5) against the Embree-traced displaced base mesh
// (synth/curved_trace.h) on a constant-height sphere and a small stones torus, a negative
// control that the comparison sees a relief of the wrong depth, and the command line.
#include "check/check.h"
#include "check/compare.h"
#include "core/base_surface.h"
#include "core/error.h"
#include "core/scene.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "synth/curved_trace.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json constantSphere(double level) {
    return {{"version", 1},
            {"tiled", true},
            // 32 samples per tile: the mesh's facets lie inside the smooth sphere by the sagitta of
            // half a cell diagonal, 6e-4 of the radius, under 2% of a 64-pixel image's pixel.
            {"height", {{"generator", "plane"}, {"size", 32}, {"level", level}}},
            {"depth", 0.1},
            {"ambient", {{"value", {0.02, 0.02, 0.02}}}},
            {"diffuse", {{"model", "lambert"}, {"map", {{"value", {0.6, 0.6, 0.6, 0}}}}}},
            {"base", {{"shape", "sphere"}, {"params", {{"radius", 1.0}, {"repeat", {4, 2}}}}}}};
}

json stonesTorus() {
    return {
        {"version", 1},
        {"tiled", true},
        {"height", {{"generator", "stones"}, {"size", 32}, {"stones", 3}, {"seed", 5}}},
        {"depth", 0.1},
        {"ambient", {{"value", {0.02, 0.02, 0.02}}}},
        {"diffuse", {{"model", "oren-nayar"}, {"map", {{"generator", "stones-albedo"}}}}},
        {"specular", {{"model", "cook-torrance"}, {"map", {{"value", {0.04, 0.04, 0.04, 0.3}}}}}},
        {"base",
         {{"shape", "torus"},
          {"params", {{"major_radius", 1.0}, {"minor_radius", 0.4}, {"repeat", {4, 2}}}}}}};
}

CheckOptions quiet(int size, const fs::path& dir = {}) {
    CheckOptions o;
    o.size = size;
    o.progress = false;
    o.output_dir = dir;
    return o;
}

TEST(CurvedCheck, ConstantHeightSphereAgreesWithTheGroundTruth) {
    const Scene scene = sceneFromJson(constantSphere(1.0), {});
    const CheckResult r =
        runCheck(scene, parsePairs("30,45:35,60;70,200:60,120;0,0:80,90"), quiet(64));
    for (const PairResult& p : r.pairs) {
        EXPECT_FALSE(p.grazing);  // curved: no view is set apart
        // Both draw the silhouette of the sphere of radius R + k depth (GL the smooth one,
        // Embree its inscribed mesh): measured agreement 0.9995-1 (at most 2 of 4096 pixels,
        // on the silhouette); 0.998 allows 8.
        EXPECT_GE(p.metrics.coverageAgreement(), 0.998) << p.pair.text();
        // Measured 67.6-76.3 dB on llvmpipe (blended mesh normals against the smooth frame);
        // 55 dB (RMS 1.8e-3) still fails any relief or lighting mistake.
        EXPECT_GE(p.metrics.psnr(), 55.0) << p.pair.text();
    }
}

TEST(CurvedCheck, StonesTorusMeetsTheTargetsAndWritesTheReport) {
    const Scene scene = sceneFromJson(stonesTorus(), {});
    const fs::path dir = test::tempDir("curved_check") / "out";
    const std::vector<ViewLightPair> all = defaultCurvedPairs();
    const std::vector<ViewLightPair> pairs(all.begin(), all.begin() + 3);
    const CheckResult r = runCheck(scene, pairs, quiet(64, dir));
    ASSERT_EQ(r.pairs.size(), 3u);
    // Measured on llvmpipe: PSNR 46.3-49.0 dB, coverage agreement 0.9978-0.9990 per pair;
    // the flat check's targets (median 40 dB, 99.5%) hold with margin.
    EXPECT_GE(r.all.median_psnr, kTargetMedianPsnr);
    EXPECT_GE(r.all.min_coverage_agreement, kTargetCoverageAgreement);
    EXPECT_TRUE(r.all.meets_target);

    std::ifstream in(dir / "check.json");
    const json j = json::parse(in);
    EXPECT_EQ(j.at("base").at("shape"), "torus");
    EXPECT_GT(j.at("base").at("height_scale").get<double>(), 0.0);
    EXPECT_EQ(j.at("pairs").size(), 3u);
    for (const json& p : j.at("pairs")) {
        EXPECT_TRUE(std::isfinite(p.at("psnr_db").get<double>()));
        EXPECT_TRUE(fs::exists(dir / p.at("image").get<std::string>()));
    }
}

TEST(CurvedCheck, SeesAReliefOfTheWrongDepth) {
    // Negative control: GL renders the sphere displaced by height 1, Embree by 0.7. The
    // silhouettes differ by 0.3 k depth = 0.038 world units, about a pixel of the ~54-pixel
    // disc, so a ring of pixels disagrees; the check must report it.
    const Scene gl_scene = sceneFromJson(constantSphere(1.0), {});
    const Scene embree_scene = sceneFromJson(constantSphere(0.7), {});
    HeadlessRenderer gl(surfacePackage(gl_scene));
    const CurvedTracer tracer(embree_scene);
    ViewSpec spec;
    spec.theta = 0.5f;
    spec.phi = 0.8f;
    spec.width = spec.height = 64;
    const Camera camera = makeCamera(gl.textures().info(), spec);
    RenderSettings settings;
    settings.mode = RenderMode::Relief;
    settings.light = glm::normalize(glm::vec3(0.3f, 0.5f, 0.8f));
    CurvedCamera cc;
    cc.eye = camera.eye;
    cc.inv_view_proj = camera.inv_view_proj;
    cc.width = camera.width;
    cc.height = camera.height;
    const PairMetrics m =
        compareRenders(gl.render(camera, settings), tracer.render(cc, settings.light));
    EXPECT_LT(m.coverageAgreement(), kTargetCoverageAgreement);
    EXPECT_GT(m.gl_covered, m.embree_covered);
}

TEST(CurvedCheckCli, RunsOnTheShippedSphere) {
    const fs::path dir = test::tempDir("curved_check_cli") / "out";
    std::string output;
    const int status = test::runCommand(
        test::binPath("btf-check").string() + " " +
            test::sourcePath("scenes/sphere.json").string() +
            " --set height.size=32 --size 32 --pairs 30,45:35,60 -q -o " + dir.string(),
        &output);
    ASSERT_EQ(status, 0) << output;
    std::ifstream in(dir / "check.json");
    const json j = json::parse(in);
    EXPECT_EQ(j.at("base").at("shape"), "sphere");
    EXPECT_EQ(j.at("pairs").size(), 1u);

    // --object-shadows is for curved bases only: one line, non-zero, nothing written.
    const fs::path flat_dir = test::tempDir("curved_check_cli_flat") / "out";
    const int flat_status = test::runCommand(test::binPath("btf-check").string() + " " +
                                                 test::sourcePath("scenes/plane.json").string() +
                                                 " --object-shadows -q -o " + flat_dir.string(),
                                             &output);
    EXPECT_NE(flat_status, 0);
    EXPECT_NE(output.find("--object-shadows"), std::string::npos) << output;
    EXPECT_FALSE(fs::exists(flat_dir));
}

}  // namespace
}  // namespace btf
