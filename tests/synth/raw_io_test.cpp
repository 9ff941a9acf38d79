// The raw BTF file: a bit-exact round trip, the documented layout, and refusal of files that
// disagree with it.
#include "synth/raw_io.h"
#include "core/error.h"
#include "core/limits.h"
#include "synth/rng.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

namespace btf {
namespace {

RawBtf randomRaw(int r, uint64_t seed) {
    RawBtf raw(r);
    Rng rng(seed, 0, 0, 0, 0);
    for (float& x : raw.rgb) x = 4.0f * rng.uniform();
    for (float& x : raw.mask) x = rng.uniform() < 0.2f ? 0.0f : rng.uniform();
    return raw;
}

TEST(RawIo, RoundTripIsBitExact) {
    const auto dir = test::tempDir("raw_io_round_trip");
    const RawBtf raw = randomRaw(8, 1);  // kResolution.min: the reader refuses less
    writeRawBtf(dir / "raw.exr", raw, {"{\"name\": \"x\"}", 42});
    RawBtfInfo info;
    const RawBtf back = readRawBtf(dir / "raw.exr", &info);
    ASSERT_EQ(back.resolution, 8);
    EXPECT_EQ(std::memcmp(back.rgb.data(), raw.rgb.data(), raw.rgb.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(back.mask.data(), raw.mask.data(), raw.mask.size() * sizeof(float)), 0);
    EXPECT_EQ(info.scene_json, "{\"name\": \"x\"}");
    EXPECT_EQ(info.seed, 42u);
    // No temporary left beside the file.
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
        files += entry.is_regular_file();
    EXPECT_EQ(files, 1);
}

TEST(RawIo, LayoutIsTheDocumentedMosaic) {
    const auto dir = test::tempDir("raw_io_layout");
    const int r = 8;
    const RawBtf raw = randomRaw(r, 2);
    writeRawBtf(dir / "raw.exr", raw);
    auto in = OIIO::ImageInput::open((dir / "raw.exr").string());
    ASSERT_TRUE(in);
    // Part 0: the masks, view w at tile (w % 9, w / 9).
    ASSERT_EQ(in->spec().get_string_attribute("oiio:subimagename"), "mask");
    ASSERT_EQ(in->spec().width, 9 * r);
    std::vector<float> mask(size_t(81) * r * r);
    ASSERT_TRUE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, mask.data()));
    const int w = 40, x = 2, y = 1;
    EXPECT_EQ(mask[size_t((w / 9) * r + y) * 9 * r + (w % 9) * r + x], raw.viewMask(w)[y * r + x]);
    // Part 1 + v: view v's light images, light l at tile (l % 9, l / 9), RGB.
    const int v = 17, l = 70;
    ASSERT_TRUE(in->seek_subimage(1 + v, 0));
    EXPECT_EQ(in->spec().get_string_attribute("oiio:subimagename"), "view17");
    EXPECT_EQ(in->spec().nchannels, 3);
    std::vector<float> image(size_t(81) * r * r * 3);
    ASSERT_TRUE(in->read_image(1 + v, 0, 0, 3, OIIO::TypeDesc::FLOAT, image.data()));
    for (int c = 0; c < 3; ++c)
        EXPECT_EQ(image[(size_t((l / 9) * r + y) * 9 * r + (l % 9) * r + x) * 3 + c],
                  raw.image(v, l)[(y * r + x) * 3 + c]);
    EXPECT_FALSE(in->seek_subimage(82, 0));
}

TEST(RawIo, RefusesFilesThatDisagree) {
    const auto dir = test::tempDir("raw_io_refuse");
    // Missing file.
    EXPECT_THROW(readRawBtf(dir / "missing.exr"), Error);
    // An ordinary image: not a raw BTF.
    {
        auto out = OIIO::ImageOutput::create("exr");
        OIIO::ImageSpec spec(8, 8, 3, OIIO::TypeDesc::FLOAT);
        std::vector<float> pixels(8 * 8 * 3, 0.5f);
        ASSERT_TRUE(out->open((dir / "plain.exr").string(), spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
        out->close();
    }
    try {
        readRawBtf(dir / "plain.exr");
        FAIL() << "accepted a plain image";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("plain.exr"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not a raw BTF"), std::string::npos) << e.what();
    }
    // A raw BTF with a negative radiance: refused with the part named.
    RawBtf bad = randomRaw(8, 3);
    bad.image(5, 7)[0] = -1.0f;
    writeRawBtf(dir / "negative.exr", bad);
    try {
        readRawBtf(dir / "negative.exr");
        FAIL() << "accepted a negative radiance";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("view05"), std::string::npos) << e.what();
    }
    // A resolution outside core/limits.h (kResolution.min - 1 fits in a test; the maximum's
    // raw BTF would not) or not a power of two: refused naming the attribute.
    for (const int r : {int(kResolution.min) - 1, 12}) {
        const auto file = dir / ("r" + std::to_string(r) + ".exr");
        writeRawBtf(file, randomRaw(r, 5));
        const std::string message = test::errorOf([&] { readRawBtf(file); });
        EXPECT_NE(message.find("btf:resolution " + std::to_string(r)), std::string::npos)
            << message;
    }
    // Buffers that do not match the resolution: nothing written.
    RawBtf broken = randomRaw(2, 4);
    broken.rgb.pop_back();
    EXPECT_THROW(writeRawBtf(dir / "broken.exr", broken), Error);
    EXPECT_FALSE(std::filesystem::exists(dir / "broken.exr"));
}

// A slice: only its views come back, the others stay 0 with coverage 0; its header says
// which slice of which scene; the whole-file reader refuses it.
TEST(RawIo, SliceRoundTripHoldsOnlyItsViews) {
    const auto dir = test::tempDir("raw_io_slice");
    const RawBtf raw = randomRaw(8, 6);
    // Field by field: GCC 12 at -O3 warns (falsely) that the nested aggregate's string may be
    // used uninitialized when the whole struct is brace-initialized.
    RawPartInfo info;
    info.scene = RawBtfInfo{"{}", 9};
    info.scene_hash = "0123456789abcdef";
    info.slice = 1;
    info.slices = 4;
    info.views = {1, 5, 9, 77};
    info.resolution = 8;
    writeRawPart(dir / "part.exr", raw, info);
    const RawPartInfo header = readRawPartHeader(dir / "part.exr");
    EXPECT_EQ(header.scene_hash, "0123456789abcdef");
    EXPECT_EQ(header.slice, 1);
    EXPECT_EQ(header.slices, 4);
    EXPECT_EQ(header.views, info.views);
    EXPECT_EQ(header.resolution, 8);
    EXPECT_EQ(header.scene.seed, 9u);
    RawBtf back;
    readRawPart(dir / "part.exr", back);
    ASSERT_EQ(back.resolution, 8);
    const size_t image = back.pixelCount() * 3;
    for (int v = 0; v < 81; ++v) {
        const bool held = std::find(info.views.begin(), info.views.end(), v) != info.views.end();
        for (int l = 0; l < 81; l += 20)
            EXPECT_EQ(std::memcmp(back.image(v, l), held ? raw.image(v, l) : RawBtf(8).image(v, l),
                                  image * sizeof(float)),
                      0)
                << v << " " << l;
        EXPECT_EQ(back.viewMask(v)[3], held ? raw.viewMask(v)[3] : 0.0f) << v;
    }
    EXPECT_NE(test::errorOf([&] { readRawBtf(dir / "part.exr"); }).find("slice 1/4"),
              std::string::npos);
    writeRawBtf(dir / "whole.exr", raw);
    EXPECT_NE(test::errorOf([&] { readRawPartHeader(dir / "whole.exr"); }).find("not a slice"),
              std::string::npos);
    info.views = {5, 1};
    EXPECT_THROW(writeRawPart(dir / "unsorted.exr", raw, info), Error);
    EXPECT_FALSE(std::filesystem::exists(dir / "unsorted.exr"));
}

}  // namespace
}  // namespace btf
