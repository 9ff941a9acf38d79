// btf-check (check/check.h): GL relief mapping against Embree through runCheck on plane and a
// small stones, the comparison's own arithmetic, a negative control that the check catches a
// broken renderer, and the command line's one-line errors.
#include "check/check.h"
#include "check/compare.h"
#include "core/error.h"
#include "core/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json readJson(const fs::path& path) {
    std::ifstream in(path);
    return json::parse(in);
}

// Every pair and summary field check.json promises, finite; one PNG per pair.
void expectCompleteOutput(const fs::path& dir, const CheckResult& r) {
    ASSERT_TRUE(fs::exists(dir / "check.json"));
    const json j = readJson(dir / "check.json");
    EXPECT_EQ(j.at("metrics").at("psnr_peak").get<double>(), 1.0);
    ASSERT_EQ(j.at("pairs").size(), r.pairs.size());
    for (const json& p : j.at("pairs")) {
        for (const char* key : {"mse", "psnr_db", "max_error", "coverage_agreement"}) {
            ASSERT_TRUE(p.at(key).is_number()) << key;
            EXPECT_TRUE(std::isfinite(p.at(key).get<double>())) << key;
        }
        EXPECT_TRUE(p.at("view").at("theta").is_number());
        EXPECT_TRUE(p.at("light").at("phi").is_number());
        EXPECT_TRUE(p.at("grazing").is_boolean());
        EXPECT_TRUE(fs::exists(dir / p.at("image").get<std::string>()));
    }
    for (const char* set : {"away_from_grazing", "all"}) {
        const json& s = j.at("overall").at(set);
        EXPECT_TRUE(std::isfinite(s.at("median_psnr_db").get<double>())) << set;
        EXPECT_TRUE(std::isfinite(s.at("min_coverage_agreement").get<double>())) << set;
    }
    EXPECT_EQ(j.at("targets").at("met").get<bool>(), r.away_from_grazing.meets_target);
}

TEST(Check, ComparisonArithmetic) {
    // 2 x 2: one pixel off by 0.1 in all channels, one covered only by GL, two equal.
    Image gl(2, 2, 4, 0.5f), embree(2, 2, 4, 0.5f);
    for (Image* im : {&gl, &embree})
        for (size_t t = 0; t < im->texelCount(); ++t) im->data[t * 4 + 3] = 1.0f;
    for (int c = 0; c < 3; ++c) gl.at(0, 0, c) = 0.6f;
    embree.at(1, 1, 3) = 0.0f;
    const PairMetrics m = compareRenders(gl, embree);
    EXPECT_EQ(m.both_covered, 3);
    EXPECT_EQ(m.coverage_agree, 3);
    EXPECT_DOUBLE_EQ(m.coverageAgreement(), 0.75);
    // MSE over the 3 pixels both cover: 0.1^2 in one of them; float 0.6 - 0.5 is 0.1 to 1e-7
    EXPECT_NEAR(m.mse, 0.01 / 3.0, 1e-8);
    EXPECT_NEAR(m.psnr(), 10.0 * std::log10(3.0 / 0.01), 1e-4);
    EXPECT_NEAR(m.max_error, 0.1, 1e-6);

    // resolveSamples: a 2 x 2 block with 3 covered samples -> coverage 3/4, mean of those 3.
    Image fine(2, 2, 4, 0.0f);
    const float values[4] = {0.2f, 0.4f, 0.6f, 9.0f};
    for (int t = 0; t < 4; ++t) {
        for (int c = 0; c < 3; ++c) fine.data[size_t(t) * 4 + c] = values[t];
        fine.data[size_t(t) * 4 + 3] = t < 3 ? 1.0f : 0.0f;
    }
    const Image coarse = resolveSamples(fine, 2, 2);
    ASSERT_EQ(coarse.width, 1);
    EXPECT_FLOAT_EQ(coarse.at(0, 0, 3), 0.75f);
    EXPECT_NEAR(coarse.at(0, 0, 0), 0.4f, 1e-6f);  // float sum of three values
}

TEST(Check, PlaneAgreesToRounding) {
    const Scene scene = loadScene(test::sourcePath("scenes/plane.json"), {"shadows=true"});
    const fs::path dir = test::tempDir("check_plane") / "out";  // runCheck creates it
    CheckOptions options;
    options.size = 16;
    options.output_dir = dir;
    options.progress = false;
    const CheckResult r = runCheck(scene, defaultPairs(), options);
    ASSERT_EQ(r.pairs.size(), defaultPairs().size());
    expectCompleteOutput(dir, r);
    for (const PairResult& p : r.pairs) {
        SCOPED_TRACE(p.pair.text());
        // depth 0: every ray meets the plane in both renderers
        EXPECT_EQ(p.metrics.coverage_agree, p.metrics.pixels);
        EXPECT_EQ(p.metrics.both_covered, p.metrics.pixels);
        // Lambert on normal (0, 0, 1) by the same float formula on both sides: rounding only,
        // 1e-6 of radiances up to 0.16 (measured: at most 1e-9)
        EXPECT_LE(p.metrics.max_error, 1e-6);
    }
    EXPECT_TRUE(r.away_from_grazing.meets_target);
    EXPECT_TRUE(r.all.meets_target);
}

// Small stones: steep flanks, side walls, Oren-Nayar + Cook-Torrance, ambient and shadows.
CheckResult smallStones(const fs::path& dir, int cone_steps = RenderSettings{}.cone_steps,
                        int binary_steps = RenderSettings{}.binary_steps) {
    const Scene scene =
        loadScene(test::sourcePath("scenes/stones.json"), {"shadows=true", "height.size=64"});
    CheckOptions options;
    options.size = 32;
    options.output_dir = dir;
    options.progress = false;
    options.gl.cone_steps = cone_steps;
    options.gl.binary_steps = binary_steps;
    return runCheck(scene, defaultPairs(), options);
}

TEST(Check, SmallStonesMeetTheTargets) {
    const fs::path dir = test::tempDir("check_stones");
    const CheckResult r = smallStones(dir);
    expectCompleteOutput(dir, r);
    for (const PairResult& p : r.pairs) {
        std::printf("stones %-16s PSNR %7.2f dB, max error %.3g, coverage %.4f%s\n",
                    p.pair.text().c_str(), p.metrics.psnr(), p.metrics.max_error,
                    p.metrics.coverageAgreement(), p.grazing ? " (grazing)" : "");
        // the per-pair target (measured: >= 0.999, one pixel of 1024 at worst)
        if (!p.grazing) {
            EXPECT_GE(p.metrics.coverageAgreement(), kTargetCoverageAgreement);
        }
    }
    // Measured median 132 dB: the median pair differs by float rounding only. 80 dB still
    // means no pixel of it is visibly off (one pixel wrong by 0.01 in a 32^2 image is 70 dB),
    // with margin for another GL driver's rounding; far stricter than the 40 dB.
    EXPECT_GE(r.away_from_grazing.median_psnr, 80.0);
    EXPECT_TRUE(r.away_from_grazing.meets_target);
}

TEST(Check, CatchesATruncatedStepping) {
    // Negative control: 2 cone steps and no binary search leave most rays short of the
    // surface (misses) or stopped a cone step past it; the check must see that.
    const CheckResult r = smallStones(fs::path(), 2, 0);
    EXPECT_LT(r.away_from_grazing.min_coverage_agreement, kTargetCoverageAgreement);
    EXPECT_FALSE(r.away_from_grazing.meets_target);
}

TEST(Check, ParsesPairs) {
    const std::vector<ViewLightPair> p = parsePairs("30,45:60,-90;0,0:85,370;");
    ASSERT_EQ(p.size(), 2u);
    EXPECT_FLOAT_EQ(p[0].view_phi, 45.0f);
    EXPECT_FLOAT_EQ(p[0].light_phi, 270.0f);  // wrapped into [0, 360)
    EXPECT_FLOAT_EQ(p[1].light_theta, 85.0f);
    EXPECT_FLOAT_EQ(p[1].light_phi, 10.0f);
    for (const char* bad : {"", "30,0", "30,0:abc", "90,0:0,0", "30,0:91,0", "30,0,1:0,0",
                            "30,0:0,0;;10,0:0,0", "nan,0:0,0"})
        EXPECT_THROW(parsePairs(bad), Error) << bad;
    // every default pair lies in the 81-direction set's rings, with grazing views included
    int grazing = 0;
    for (const ViewLightPair& q : defaultPairs()) grazing += q.view_theta >= kGrazingViewTheta;
    EXPECT_GT(grazing, 0);
}

// btf-check as a command: non-zero exit, exactly one line naming the problem, no output.
void expectOneLineError(const std::string& arguments, const std::string& needle) {
    const fs::path dir = test::tempDir("check_cli") / "out";
    std::string output;
    const int status = test::runCommand(
        test::binPath("btf-check").string() + " " + arguments + " -o " + dir.string(), &output);
    EXPECT_NE(status, 0) << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
    EXPECT_EQ(output.rfind("btf-check: ", 0), 0u) << output;
    EXPECT_NE(output.find(needle), std::string::npos) << output;
    EXPECT_FALSE(fs::exists(dir));
}

TEST(CheckCli, OneLineErrors) {
    const std::string plane = test::sourcePath("scenes/plane.json").string();
    expectOneLineError("/nonexistent/scene.json", "/nonexistent/scene.json");
    expectOneLineError(plane + " --pairs '30,0:abc'", "--pairs");
    expectOneLineError(plane + " --pairs '95,0:0,0'", "view theta");
    expectOneLineError(plane + " --spp 3", "--spp");
    expectOneLineError(plane + " --set depth=-1", "depth");
}

}  // namespace
}  // namespace btf
