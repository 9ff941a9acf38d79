// The environment fuzz target's kept inputs and seeds (tests/fuzz/crashers/environment/,
// tests/fuzz/corpus/environment/; README, "Hardening") replayed through the target's body:
// each refused with an Error or accepted with finite light everywhere; and the seeds read as
// intended, so the fuzzer starts from maps the reader takes (the NaN one excepted).
#include "fuzz/fuzz_targets.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

// As in tests/fuzz/fuzz_environment.cpp: OpenImageIO 2.4's PNG reader leaks its error string
// when libpng gives up on a corrupt file (one kept input is such a PNG); only the slow
// unwinder sees the frame the suppression names. Read by the sanitizer builds only.
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() {
    return "leak:OpenImageIO_v2_4::PNGInput::PngReadCallback\n";
}
extern "C" const char* __asan_default_options();
extern "C" const char* __asan_default_options() {
    return "fast_unwind_on_malloc=0";
}

namespace {

namespace fs = std::filesystem;
using namespace btf;

TEST(EnvironmentFuzzReplay, EveryKeptInputAndSeedIsRefusedOrLightsFinitely) {
    int replayed = 0;
    for (const char* folder :
         {"tests/fuzz/crashers/environment", "tests/fuzz/corpus/environment"}) {
        const fs::path dir = test::sourcePath(folder);
        if (!fs::is_directory(dir)) continue;
        for (const auto& entry : fs::directory_iterator(dir)) {
            SCOPED_TRACE(entry.path().string());
            const std::string input = test::readFile(entry.path());
            EXPECT_NO_THROW(
                fuzz::environment(reinterpret_cast<const uint8_t*>(input.data()), input.size()));
            ++replayed;
        }
    }
    EXPECT_GE(replayed, 8);  // the seeds and the kept PNG at least: a moved folder must fail
    fs::remove_all(fuzz::workDir());
}

TEST(EnvironmentFuzzReplay, TheSeedsReadAsWritten) {
    const fs::path dir = test::sourcePath("tests/fuzz/corpus/environment");
    for (const char* name :
         {"uniform.exr", "grey.exr", "half_rgba.exr", "ldr.png", "sun_1e6.hdr", "sun_1e6.exr"}) {
        SCOPED_TRACE(name);
        EXPECT_NO_THROW(makeEnvironment({{"file", (dir / name).string()}}, dir, 0.0f));
    }
    // The 10^6 sun stays a 10^6 sun: a sky of 0.1 gives 0.1 pi, the sun's texel (column 5 of
    // 16, row 1 of 8: theta from pi/8 to pi/4) adds 10^6 x its cosine-weighted solid angle.
    const Environment sun = makeEnvironment({{"file", (dir / "sun_1e6.exr").string()}}, dir, 0.0f);
    const double pi = 3.14159265358979, s0 = std::sin(pi / 8), s1 = std::sin(pi / 4);
    const double expected = 0.1 * pi + (1e6 - 0.1) * (2 * pi / 16) * (s1 * s1 - s0 * s0) / 2;
    EXPECT_TRUE(fuzz::finiteLight(sun.horizontalIrradiance()));
    // float texel sums over 64 texels: well inside 1e-4 relative
    EXPECT_NEAR(sun.horizontalIrradiance().x, expected, 1e-4 * expected);
    const std::string message = test::errorOf([&] {
        makeEnvironment({{"file", (dir / "nan.exr").string()}}, dir, 0.0f);
    });
    EXPECT_NE(message.find("non-finite radiance at texel (2, 1)"), std::string::npos) << message;
}

}  // namespace
