// core/pixel_read.h against OpenImageIO's own read_image: the same values for each stored
// layout the readers meet (one type, per-channel types, several bands, the native type read
// directly, a data window off the origin).
#include "core/pixel_read.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace btf;

// A w x h part with the given channel types, values varied enough to round differently.
fs::path writePart(const fs::path& file, int w, int h, const std::vector<OIIO::TypeDesc>& types,
                   int y0 = 0) {
    OIIO::ImageSpec spec(w, h, int(types.size()), types[0]);
    spec.y = y0;
    spec.full_y = y0;
    if (types.size() > 1) spec.channelformats = types;
    std::vector<float> values(size_t(w) * size_t(h) * types.size());
    for (size_t i = 0; i < values.size(); ++i)
        values[i] = float(std::sin(double(i) * 0.37) * 1000.0 + double(i % 13) / 7.0);
    auto out = OIIO::ImageOutput::create(file.string());
    EXPECT_TRUE(out && out->open(file.string(), spec));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, values.data()));
    out->close();
    return file;
}

// readPixels and read_image of part 0 as `type`, byte for byte.
void expectSameAsReadImage(const fs::path& file, OIIO::TypeDesc type) {
    auto in = OIIO::ImageInput::open(file.string());
    ASSERT_TRUE(in);
    const OIIO::ImageSpec spec = in->spec();
    const size_t bytes =
        size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels) * type.size();
    std::vector<unsigned char> ours(bytes, 0xAB), theirs(bytes, 0xCD);
    ASSERT_TRUE(readPixels(*in, 0, type, ours.data())) << in->geterror();
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, type, theirs.data())) << in->geterror();
    EXPECT_TRUE(ours == theirs);
}

TEST(PixelRead, MatchesReadImageForEachLayout) {
    const fs::path dir = test::tempDir("pixel_read");
    const OIIO::TypeDesc half = OIIO::TypeDesc::HALF, f = OIIO::TypeDesc::FLOAT,
                         u = OIIO::TypeDesc::UINT;
    // 300 x 5000 RGB float rows are 3.5 KiB: about 4 MiB bands make 5 of them, the last short.
    const fs::path tall = writePart(dir / "tall.exr", 300, 5000, {f, f, f});
    expectSameAsReadImage(tall, f);  // the stored type: read directly
    expectSameAsReadImage(tall, half);
    const fs::path halves = writePart(dir / "half.exr", 40, 30, {half, half, half, half});
    expectSameAsReadImage(halves, f);
    expectSameAsReadImage(halves, half);
    const fs::path mixed = writePart(dir / "mixed.exr", 33, 17, {half, f, half});
    expectSameAsReadImage(mixed, f);
    expectSameAsReadImage(writePart(dir / "uint.exr", 16, 8, {u, u}), f);
    const fs::path window = writePart(dir / "window.exr", 20, 10, {f, f, f}, 7);
    expectSameAsReadImage(window, half);
    // The layouts are the ones meant: several bands, per-channel types, a shifted window.
    EXPECT_LT(pixel_read_detail::bandRows(300 * 3 * 4, 5000) * 2, 5000);
    EXPECT_EQ(OIIO::ImageInput::open(mixed.string())->spec().channelformats.size(), 3u);
    EXPECT_EQ(OIIO::ImageInput::open(window.string())->spec().y, 7);
}

}  // namespace
