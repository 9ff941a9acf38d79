// The environment end to end: btf-check --environment (GL relief with the sky on the 81
// directions against Embree's same discretization, and that against Embree converged) on the
// plane and a small stones, and btf-synth --image VT,VP:env with its refusals.
#include "check/check.h"
#include "core/error.h"
#include "core/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<ViewLightPair> views() {
    // the lights are ignored under --environment
    return parsePairs("0,0:0,0;34,30:0,0;51,200:0,0;68,120:0,0");
}

CheckOptions environmentOptions(const fs::path& dir) {
    CheckOptions o;
    o.environment = true;
    o.progress = false;
    o.output_dir = dir;
    return o;
}

TEST(EnvironmentCheck, PlaneUnderTheSkyAgreesExactly) {
    const Scene scene = loadScene(test::sourcePath("scenes/plane.json"),
                                  {"light.environment.generator=sky", "light.samples=16"});
    const fs::path dir = test::tempDir("plane");
    const CheckResult r = runCheck(scene, views(), environmentOptions(dir));
    for (const PairResult& p : r.pairs) {
        // a flat Lambert field: both sum the same 81 unshadowed directions; float rounding
        EXPECT_GT(p.metrics.psnr(), 120.0) << p.pair.text();
        EXPECT_EQ(p.metrics.coverageAgreement(), 1.0) << p.pair.text();
        ASSERT_TRUE(p.discretization.has_value());
    }
    const json j = json::parse(std::ifstream(dir / "check.json"));
    EXPECT_EQ(j.at("pairs").at(0).at("light"), "environment");
    EXPECT_TRUE(j.at("environment").at("discretization").at("median_psnr_db").is_number());
}

TEST(EnvironmentCheck, StonesMeetTheTarget) {
    const Scene scene =
        loadScene(test::sourcePath("scenes/stones.json"),
                  {"light.environment.generator=sky", "light.environment.sun=[40,70]",
                   "height.size=64", "btf.resolution=16", "light.samples=16"});
    const CheckResult r = runCheck(scene, views(), environmentOptions(test::tempDir("stones")));
    // README, btf-check: the same target as under a directional light
    EXPECT_GE(r.away_from_grazing.median_psnr, kTargetMedianPsnr);
    EXPECT_GE(r.away_from_grazing.min_coverage_agreement, kTargetCoverageAgreement);
    for (const PairResult& p : r.pairs) {
        // the 81 directions against the converged sky: neither far off nor exact
        EXPECT_GT(p.discretization->psnr(), 20.0) << p.pair.text();
        EXPECT_LT(p.discretization->psnr(), 120.0) << p.pair.text();
    }
}

TEST(EnvironmentCheck, RefusesWithoutAnEnvironment) {
    const Scene scene = loadScene(test::sourcePath("scenes/plane.json"));
    const std::string message =
        test::errorOf([&] { runCheck(scene, views(), environmentOptions({})); });
    EXPECT_NE(message.find("--environment needs a scene with light.environment"), std::string::npos)
        << message;
}

TEST(EnvironmentSynth, ImageUnderTheEnvironment) {
    const fs::path dir = test::tempDir("synth");
    const std::string synth = test::binPath("btf-synth").string();
    const std::string scene = test::sourcePath("scenes/plane.json").string();
    std::string log;
    ASSERT_EQ(test::runCommand(synth + " " + scene +
                                   " --set light.environment.value=2 -q --image 30,0:env -o " +
                                   (dir / "env.exr").string(),
                               &log),
              0)
        << log;
    const Image image = readImage(dir / "env.exr");
    // a uniform sky over the flat Lambert plane: albedo x L = 0.5 x 2, the closed form
    EXPECT_FLOAT_EQ(image.at(8, 8, 0), 1.0f);
    EXPECT_EQ(
        test::runCommand(
            synth + " " + scene + " -q --image 30,0:env -o " + (dir / "none.exr").string(), &log),
        1);
    EXPECT_NE(log.find("btf-synth: --image ...:env needs a scene with light.environment"),
              std::string::npos)
        << log;
    EXPECT_FALSE(fs::exists(dir / "none.exr"));
}

}  // namespace
}  // namespace btf
