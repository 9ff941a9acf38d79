// btf-view's window (runtime/viewer/viewer.h) under Xvfb: a screenshot after a few frames has the
// window's size, shows the surface, and is the same image btf-view --headless renders for the
// same flags; and the one-line errors without a display, for a missing package and for too
// old a GL version.
#include "core/image.h"
#include "core/package.h"
#include "test_package.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <utility>

namespace btf {
namespace {

namespace fs = std::filesystem;

// xvfb-run with a 24-bit screen (GLX needs a TrueColor visual) larger than any window below.
// -a takes the first free server number from `first`; each test starts from its own so that
// tests running at once do not race for the same number. -f keeps the X authority file in the
// test's own folder: without it xvfb-run makes a temporary folder under /tmp of its own and
// fails when it cannot remove it (in CI: "problem while cleaning up temporary directory").
std::string xvfb(int first, const fs::path& dir) {
    const fs::path authority = dir / "Xauthority";
    std::ofstream(authority).close();
    return "xvfb-run -a -n " + std::to_string(first) + " -f " + authority.string() +
           " -s '-screen 0 1280x1024x24' ";
}

bool haveXvfb() {
    return test::runCommand("command -v xvfb-run") == 0;
}

// Each test makes its own folder and package: ctest runs the tests of this file as separate
// processes, possibly at once, and tempDir() wipes a folder that another one may be using.
// The package: test_package.h's (random BTF parts, a smooth height field) as a solid block,
// deep enough for shadows and silhouettes.
fs::path makePackage(const std::string& name) {
    const fs::path dir = test::tempDir("viewer_" + name);
    const fs::path package = dir / "test.btf.exr";
    test::TestPackageOptions o;
    o.tiled = false;
    o.depth = 0.15f;
    o.height_size = 32;
    writePackage(package, test::makeTestPackage(o));
    return package;
}

std::string view(const std::string& prefix, const std::string& arguments, int* status) {
    std::string output;
    *status =
        test::runCommand(prefix + test::binPath("btf-view").string() + " " + arguments, &output);
    return output;
}

// btf-view in a window under xvfb-run, judged by its own output and exit status only:
// xvfb-run adds lines and changes the status of its own (it failed once in CI to remove its
// temporary folder after btf-view had exited, printing a second line and exiting 5), so the
// viewer's output and status go to files in `dir` from inside the display's session. Where
// the viewer never ran (Xvfb did not start), the status is -1 and the output is xvfb-run's.
std::string viewInWindow(int first_display, const std::string& environment,
                         const std::string& arguments, const fs::path& dir, int* status) {
    const fs::path log = dir / "btf-view.log", code = dir / "btf-view.status";
    fs::remove(log);
    fs::remove(code);
    const std::string inner = environment + test::binPath("btf-view").string() + " " + arguments +
                              " > " + log.string() + " 2>&1; echo $? > " + code.string();
    // The inner command is passed in single quotes: no path or flag of these tests has one.
    EXPECT_EQ(inner.find('\''), std::string::npos) << inner;
    std::string xvfb_output;
    test::runCommand(xvfb(first_display, dir) + "sh -c '" + inner + "'", &xvfb_output);
    if (!fs::exists(code)) {
        *status = -1;
        return "btf-view did not run under xvfb-run: " + xvfb_output;
    }
    const std::string code_text = test::readFile(code);
    char* end = nullptr;
    const long value = std::strtol(code_text.c_str(), &end, 10);
    *status = end != code_text.c_str() ? int(value) : -1;  // -1: no status written
    return test::readFile(log);
}

// The flags shared by the windowed and the headless run of a comparison.
const std::string kViewFlags = "--size 160x120 --view 40,30 --light 35,120";

TEST(Viewer, ScreenshotHasTheWindowSizeAndShowsTheSurface) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run not installed (Debian package xvfb)";
    const fs::path package = makePackage("screenshot");
    const fs::path shot = package.parent_path() / "shot.png";
    int status = 0;
    const std::string output = viewInWindow(
        110, "",
        package.string() + " --size 320x240 --view 45,30 --light 40,200 --frames 3 --screenshot " +
            shot.string(),
        package.parent_path(), &status);
    ASSERT_EQ(status, 0) << output;
    ASSERT_TRUE(fs::exists(shot)) << output;
    const Image image = readImage(shot);
    ASSERT_EQ(image.width, 320);
    ASSERT_EQ(image.height, 240);
    ASSERT_EQ(image.channels, 4);  // RGB + coverage
    // The block seen from 45 degrees fills the middle of the image but not its corners: some
    // pixels are surface, some background (RGB 0, A 0), and the surface is not one flat value
    // (the hills under a light from 40 degrees have lit and shadowed sides and highlights).
    size_t covered = 0, background = 0, lit = 0;
    float lowest = 1.0f, highest = 0.0f;
    for (size_t t = 0; t < image.texelCount(); ++t) {
        const float* p = &image.data[t * 4];
        const float luminance = (p[0] + p[1] + p[2]) / 3.0f;
        if (p[3] > 0.5f) {
            ++covered;
            if (luminance > 2.0f / 255.0f) ++lit;  // two 8-bit steps above black
            lowest = std::min(lowest, luminance);
            highest = std::max(highest, luminance);
        } else {
            ++background;
            EXPECT_EQ(luminance, 0.0f) << "background pixel " << t;
        }
    }
    // The default distance fits the square's diagonal into 80% of the image height: seen from
    // 45 degrees the block covers about a fifth of a 4:3 image (19% measured), and certainly
    // more than a tenth.
    EXPECT_GT(covered, image.texelCount() / 10) << "the surface covers too little";
    EXPECT_GT(background, image.texelCount() / 20) << "no background around the block";
    EXPECT_GT(lit, covered / 2) << "most of the surface should be lit";
    // 0.05: a twentieth of the range; the hills' shading spans more, a constant image none
    EXPECT_GT(highest - lowest, 0.05f);
}

TEST(Viewer, ScreenshotEqualsTheHeadlessImage) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run not installed (Debian package xvfb)";
    const fs::path package = makePackage("headless");
    // Every mode through the orbit camera, and the rectified framing (viewer.cpp builds both
    // cameras itself).
    const std::pair<std::string, std::string> cases[] = {
        {"relief", "--mode relief"},
        {"btf", "--mode btf"},
        {"mixed", "--mode mixed"},
        {"rectified", "--mode btf --interp nearest --lod 0 --rectified"}};
    for (const auto& [name, mode_flags] : cases) {
        SCOPED_TRACE(name);
        const fs::path shot = package.parent_path() / (name + "_window.exr");
        const fs::path reference = package.parent_path() / (name + "_headless.exr");
        const std::string flags = package.string() + " " + kViewFlags + " " + mode_flags;
        int status = 0;
        std::string output =
            viewInWindow(120, "", flags + " --frames 2 --screenshot " + shot.string(),
                         package.parent_path(), &status);
        ASSERT_EQ(status, 0) << output;
        output = view("", flags + " --headless -o " + reference.string(), &status);
        ASSERT_EQ(status, 0) << output;
        const Image a = readImage(shot), b = readImage(reference);
        ASSERT_EQ(a.width, b.width);
        ASSERT_EQ(a.height, b.height);
        ASSERT_EQ(a.channels, b.channels);
        double coverage = 0.0;
        float worst = 0.0f;
        for (size_t i = 0; i < a.data.size(); ++i)
            worst = std::max(worst, std::abs(a.data[i] - b.data[i]));
        for (size_t t = 0; t < a.texelCount(); ++t) coverage += a.data[t * 4 + 3];
        EXPECT_GT(coverage, 0.2 * double(a.texelCount())) << "the surface is missing";
        // The same renderer, camera and settings on the same driver (Mesa llvmpipe through
        // GLX under Xvfb and through EGL): bit-identical here; 1e-5 leaves room for float
        // rounding on another driver and is far below one 8-bit display step (4e-3).
        EXPECT_LE(worst, 1e-5f);
    }
}

TEST(Viewer, NoDisplayIsOneLine) {
    const fs::path package = makePackage("nodisplay");
    int status = 0;
    const std::string output =
        view("env -u DISPLAY -u WAYLAND_DISPLAY ", package.string() + " --frames 1", &status);
    EXPECT_NE(status, 0) << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
    EXPECT_NE(output.find("btf-view: no display for a window (use --headless)"), std::string::npos)
        << output;
}

TEST(Viewer, MissingPackageIsOneLine) {
    const fs::path dir = test::tempDir("viewer_missing");
    const fs::path shot = dir / "shot.png";
    int status = 0;
    // no display needed: the package is read before the window opens
    const std::string output =
        view("env -u DISPLAY ",
             (dir / "nothing.btf.exr").string() + " --screenshot " + shot.string(), &status);
    EXPECT_NE(status, 0) << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
    EXPECT_NE(output.find("nothing.btf.exr"), std::string::npos) << output;
    EXPECT_FALSE(fs::exists(shot));
}

TEST(Viewer, TooOldGlIsOneLine) {
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run not installed (Debian package xvfb)";
    const fs::path package = makePackage("oldgl");
    const fs::path shot = package.parent_path() / "shot.png";
    int status = 0;
    // Mesa reports the version it is told to: a 3.3 driver cannot give a 4.5 core context.
    const std::string output = viewInWindow(130, "env MESA_GL_VERSION_OVERRIDE=3.3 ",
                                            package.string() + " --screenshot " + shot.string(),
                                            package.parent_path(), &status);
    EXPECT_NE(status, 0) << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
    EXPECT_NE(output.find("OpenGL 4.5 core not available for a window"), std::string::npos)
        << output;
    EXPECT_FALSE(fs::exists(shot));
}

}  // namespace
}  // namespace btf
