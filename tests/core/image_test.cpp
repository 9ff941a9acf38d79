// Image file I/O (core/image.h): float EXR, 8-bit and 16-bit PNG, row order, alpha kept as
// data, one-line errors naming the file, atomic writes.
#include "core/image.h"

#include "core/error.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

namespace btf {
namespace {

namespace fs = std::filesystem;

// A W x H x C image whose texels all differ (so swapped rows, columns or channels show).
Image rampImage(int w, int h, int c, float scale = 1.0f) {
    Image image(w, h, c);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k)
                image.at(x, y, k) = scale * float((y * w + x) * c + k + 1) / float(w * h * c + 1);
    return image;
}

void writeWithOiio(const fs::path& path, const Image& image, OIIO::TypeDesc type) {
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(image.width, image.height, image.channels, type);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    ASSERT_TRUE(out->open(path.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, image.data.data()));
    ASSERT_TRUE(out->close());
}

TEST(Image, ExrRoundTripIsExact) {
    const fs::path dir = test::tempDir("image_exr");
    for (int channels : {1, 3, 4}) {
        // Out-of-[0, 1] values too: EXR stores float as is.
        Image image = rampImage(7, 5, channels, 3.0f);
        image.at(2, 3, 0) = -0.75f;
        const fs::path path = dir / ("ramp" + std::to_string(channels) + ".exr");
        writeImage(path, image);
        const Image back = readImage(path);
        ASSERT_EQ(back.width, 7);
        ASSERT_EQ(back.height, 5);
        ASSERT_EQ(back.channels, channels);
        EXPECT_EQ(back.data, image.data);  // 32-bit float written and read: bit exact
    }
}

TEST(Image, Png8BitQuantisesAndClamps) {
    const fs::path dir = test::tempDir("image_png8");
    Image image = rampImage(6, 4, 3);
    image.at(0, 0, 0) = 1.5f;   // above range: clamps to 1
    image.at(1, 0, 1) = -0.5f;  // below range: clamps to 0
    writeImage(dir / "a.png", image);
    const Image back = readImage(dir / "a.png");
    ASSERT_EQ(back.channels, 3);
    EXPECT_FLOAT_EQ(back.at(0, 0, 0), 1.0f);
    EXPECT_FLOAT_EQ(back.at(1, 0, 1), 0.0f);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x)
            for (int k = 0; k < 3; ++k) {
                if ((x == 0 || x == 1) && y == 0 && k < 2) continue;
                // 8 bits: rounding to the nearest of 255 steps, plus float slack.
                EXPECT_NEAR(back.at(x, y, k), image.at(x, y, k), 0.5 / 255.0 + 1e-6);
            }
}

TEST(Image, Png16BitKeepsSixteenBits) {
    const fs::path dir = test::tempDir("image_png16");
    const Image image = rampImage(9, 3, 1);
    writeWithOiio(dir / "a.png", image, OIIO::TypeDesc::UINT16);
    const Image back = readImage(dir / "a.png");
    double worst = 0.0;
    for (size_t i = 0; i < image.data.size(); ++i)
        worst = std::max(worst, double(std::abs(back.data[i] - image.data[i])));
    // 16 bits: half a step of 65535 (plus float slack), far below the 8-bit step, so the
    // reader really used the 16 bits.
    EXPECT_LE(worst, 0.5 / 65535.0 + 1e-6);
}

TEST(Image, RowZeroIsTheFirstRowOfTheFile) {
    const fs::path dir = test::tempDir("image_rows");
    Image image(2, 3, 1, 0.0f);
    image.at(0, 0) = 1.0f;  // top-left only
    writeImage(dir / "r.exr", image);
    // Read it with OIIO directly: scanline 0 of the file must be image row 0.
    auto in = OIIO::ImageInput::open((dir / "r.exr").string());
    ASSERT_TRUE(in);
    std::vector<float> row(2);
    ASSERT_TRUE(in->read_scanline(0, 0, OIIO::TypeDesc::FLOAT, row.data()));
    EXPECT_EQ(row[0], 1.0f);
    EXPECT_EQ(row[1], 0.0f);
}

TEST(Image, PngAlphaIsDataNotCoverage) {
    // Texture maps carry sigma / shininess in alpha: colour must not be premultiplied or
    // divided by it on the way through PNG.
    const fs::path dir = test::tempDir("image_alpha");
    Image image(2, 1, 4);
    const float texels[8] = {0.8f, 0.6f, 0.4f, 0.25f, 0.2f, 0.9f, 0.1f, 0.0f};
    std::copy(texels, texels + 8, image.data.begin());
    writeImage(dir / "a.png", image);
    const Image back = readImage(dir / "a.png");
    ASSERT_EQ(back.channels, 4);
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(back.data[size_t(i)], texels[i], 0.5 / 255.0 + 1e-6);
}

TEST(Image, NonFiniteValuesSurviveExrAndAreFound) {
    const fs::path dir = test::tempDir("image_nan");
    Image image(3, 2, 2, 0.5f);
    EXPECT_EQ(findNonFinite(image), -1);
    image.at(2, 1, 1) = std::numeric_limits<float>::quiet_NaN();
    writeImage(dir / "n.exr", image);
    const Image back = readImage(dir / "n.exr");
    EXPECT_EQ(findNonFinite(back), long((1 * 3 + 2) * 2 + 1));
    Image inf(1, 1, 1, std::numeric_limits<float>::infinity());
    EXPECT_EQ(findNonFinite(inf), 0);
}

TEST(Image, MissingAndBrokenFilesNameTheFile) {
    const fs::path dir = test::tempDir("image_errors");
    const std::string missing = test::errorOf([&] { readImage(dir / "nothere.png"); });
    EXPECT_NE(missing.find("nothere.png"), std::string::npos) << missing;

    {
        std::ofstream junk(dir / "junk.png");
        junk << "this is not a png\nsecond line\n";
    }
    const std::string broken = test::errorOf([&] { readImage(dir / "junk.png"); });
    EXPECT_NE(broken.find("junk.png"), std::string::npos) << broken;
    EXPECT_EQ(broken.find('\n'), std::string::npos) << "one line: " << broken;
}

TEST(Image, WritesAreAtomicAndFailuresLeaveNothing) {
    const fs::path dir = test::tempDir("image_atomic");
    writeImage(dir / "a.exr", rampImage(4, 4, 3));
    size_t files = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
        ++files;
        EXPECT_EQ(entry.path().filename(), "a.exr") << "temporary left behind";
    }
    EXPECT_EQ(files, 1u);

    const std::string no_dir =
        test::errorOf([&] { writeImage(dir / "no" / "b.exr", rampImage(2, 2, 1)); });
    EXPECT_NE(no_dir.find("b.exr"), std::string::npos) << no_dir;
    EXPECT_FALSE(fs::exists(dir / "no" / "b.exr"));

    const std::string empty = test::errorOf([&] { writeImage(dir / "c.exr", Image()); });
    EXPECT_FALSE(empty.empty());
    EXPECT_FALSE(fs::exists(dir / "c.exr"));
}

TEST(Image, RequireRgbaNamesTheImage) {
    EXPECT_EQ(test::errorOf([] { requireRgba(Image(2, 3, 4), "the GL"); }), "");
    EXPECT_EQ(test::errorOf([] { requireRgba(Image(2, 3, 3), "the GL"); }),
              "the GL image is not a non-empty RGBA image");
    EXPECT_EQ(test::errorOf([] { requireRgba(Image(), "the truth"); }),
              "the truth image is not a non-empty RGBA image");
}

TEST(Image, RadiancePngsAreSrgbEncodedExrsLinear) {
    // IEC 61966-2-1: 0 and 1 fixed, the linear segment's end, mid grey
    EXPECT_EQ(srgbEncode(0.0f), 0.0f);
    EXPECT_NEAR(srgbEncode(1.0f), 1.0f, 1e-6f);
    EXPECT_NEAR(srgbEncode(0.0031308f), 0.04045f, 1e-5f);
    EXPECT_NEAR(srgbEncode(0.5f), 0.7353570f, 1e-6f);
    EXPECT_EQ(srgbEncode(-1.0f), 0.0f);
    const std::filesystem::path dir = test::tempDir("srgb");
    Image image(2, 1, 4, 0.0f);
    image.at(0, 0, 0) = image.at(0, 0, 1) = image.at(0, 0, 2) = 0.5f;
    image.at(0, 0, 3) = 0.5f;  // coverage stays linear
    writeRadianceImage(dir / "a.png", image);
    writeRadianceImage(dir / "a.exr", image);
    const Image png = readImage(dir / "a.png");
    // 8 bits: half a step (and the float rounding of 127.5 / 255)
    EXPECT_NEAR(png.at(0, 0, 0), 0.7353570f, 0.501f / 255.0f);
    EXPECT_NEAR(png.at(0, 0, 3), 0.5f, 0.501f / 255.0f);
    EXPECT_EQ(readImage(dir / "a.exr").at(0, 0, 0), 0.5f);
}

}  // namespace
}  // namespace btf
