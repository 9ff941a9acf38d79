// Image-set export (export/image_set.h): the datasets' names and count, values equal to the
// raw BTF within 8-bit sRGB quantization (PNG), exactly (EXR), within JPEG's loss (UBO2003),
// the zip holding the same files, and refusals that leave nothing behind.
#include "export/image_set.h"
#include "core/directions.h"
#include "core/error.h"
#include "core/image.h"
#include "export/zip_writer.h"
#include "synth/import.h"
#include "synth/raw_io.h"
#include "synth/synthetic_btf.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

namespace btf {
namespace {

constexpr int kR = 8;
constexpr int kN = kDirectionCount;

// A shaded relief with highlights above 1 and empty corners, read back through the loader.
const ExportSource& source() {
    static const ExportSource s = [] {
        const auto dir = std::filesystem::path(BTF_TEST_TMP) / "image_set_source";
        std::filesystem::create_directories(dir);
        writeRawBtf(dir / "raw.exr", syntheticSurfaceBtf(kR, 0.2f, 7));
        return loadExportSource(dir / "raw.exr");
    }();
    return s;
}

std::vector<uint8_t> readCodes(const std::filesystem::path& path) {
    auto in = OIIO::ImageInput::open(path.string());
    EXPECT_TRUE(in) << path;
    std::vector<uint8_t> codes(size_t(kR) * kR * 3);
    if (!in) return codes;
    EXPECT_EQ(in->spec().width, kR);
    EXPECT_EQ(in->spec().nchannels, 3);
    in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, codes.data());
    return codes;
}

TEST(ImageSetNames, AreTheDatasetsNamesInWholeDegrees) {
    const auto& d = source().directions;
    ImageSetOptions utia;
    EXPECT_EQ(imageSetName(utia, d[0], d[0]), "tv000_pv000/tl000_pl000_tv000_pv000.png");
    // View 7 is the 34 degree ring's phi 0, light 80 the 85 degree ring's last (phi 345).
    EXPECT_EQ(imageSetName(utia, d[7], d[80]), "tv034_pv000/tl085_pl345_tv034_pv000.png");
    utia.type = ImageFileType::Exr;
    EXPECT_EQ(imageSetName(utia, d[2], d[3]), "tv017_pv060/tl017_pl120_tv017_pv060.exr");
    ImageSetOptions ubo;
    ubo.format = ImageSetFormat::Ubo2003;
    ubo.type = ImageFileType::Jpeg;
    EXPECT_EQ(imageSetName(ubo, d[57], d[1]), "tl017 pl000 tv085 pv000.jpg");
    // Every name of the 81 x 81 set is distinct, and ring phis are multiples of 360 / count.
    std::set<std::string> names;
    for (int v = 0; v < kN; ++v)
        for (int l = 0; l < kN; ++l) names.insert(imageSetName(ubo, d[size_t(v)], d[size_t(l)]));
    EXPECT_EQ(names.size(), size_t(kN) * kN);
    EXPECT_EQ(nameDegreesPhi(d[58]), 15);                 // 24 phis on the 85 degree ring
    EXPECT_EQ(nameDegreesPhi({0.1f, 6.2831f}), 0);        // rounds to 360: wraps to 0
    EXPECT_EQ(nameDegreesTheta({1.4835299f, 0.0f}), 85);  // 85 degrees in float radians
}

TEST(ImageSetNames, EveryKnownDirectionSetNamesEachImageOnce) {
    for (const std::string& name : DirectionSet::knownNames()) {
        SCOPED_TRACE(name);
        const DirectionSet set = DirectionSet::named(name);
        std::vector<ExportDirection> d;
        for (const Direction& dir : set.directions()) d.push_back({dir.theta, dir.phi});
        std::set<std::string> names;
        for (const auto& view : d)
            for (const auto& light : d) names.insert(imageSetName({}, view, light));
        EXPECT_EQ(names.size(), d.size() * d.size());
        // Each name's angles lead back to its direction: whole degrees are within half a
        // degree (0.51: UBO2014's halves sit at exactly 0.5, plus float's rounding).
        for (size_t i = 0; i < d.size(); ++i) {
            const int found =
                set.find(float(nameDegreesTheta(d[i])), float(nameDegreesPhi(d[i])), 0.51f);
            EXPECT_EQ(found, int(i)) << nameDegreesTheta(d[i]) << " " << nameDegreesPhi(d[i]);
        }
    }
    // UBO2014's half-degree rings round away from zero.
    const Direction d = DirectionSet::ubo2014().direction(DirectionSet::ubo2014().ringStart(2));
    EXPECT_EQ(nameDegreesTheta({d.theta, d.phi}), 24);
}

TEST(ImageSetExport, UtiaPngHoldsEveryImageWithinHalfAnSrgbCode) {
    const auto out = test::tempDir("utia") / "set";
    const ImageSetResult result = writeImageSet(source(), {}, out);
    EXPECT_EQ(result.files, size_t(kN) * kN);
    size_t files = 0, folders = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(out))
        (entry.is_directory() ? folders : files) += 1;
    EXPECT_EQ(files, size_t(kN) * kN);
    EXPECT_EQ(folders, size_t(kN));  // one per view, as the UTIA database lays them out
    const auto& d = source().directions;
    double worst = 0.0;
    for (int v = 0; v < kN; v += 4)
        for (int l = 0; l < kN; l += 3) {
            const auto codes = readCodes(out / imageSetName({}, d[size_t(v)], d[size_t(l)]));
            const float* rgb = source().btf.image(v, l);
            for (size_t i = 0; i < codes.size(); ++i)
                worst = std::max(worst, std::abs(codes[i] / 255.0 - srgbEncode(rgb[i])));
        }
    // Each code is the sRGB encoding of the (clamped) linear value rounded to 8 bits: at most
    // half a step away; 1e-6 covers float's rounding of the encoding near a half step.
    EXPECT_LE(worst, 0.5 / 255.0 + 1e-6);
    EXPECT_GT(worst, 0.0);  // the values are not all on codes: a nonzero, bounded error
}

TEST(ImageSetExport, UtiaExrIsExact) {
    const auto out = test::tempDir("exr") / "set";
    ImageSetOptions options;
    options.type = ImageFileType::Exr;
    writeImageSet(source(), options, out);
    const auto& d = source().directions;
    for (int v = 0; v < kN; v += 5)
        for (int l = 0; l < kN; l += 2) {
            const Image image = readImage(out / imageSetName(options, d[size_t(v)], d[size_t(l)]));
            ASSERT_EQ(image.channels, 3);
            const float* rgb = source().btf.image(v, l);
            ASSERT_TRUE(std::equal(image.data.begin(), image.data.end(), rgb)) << v << " " << l;
        }
}

TEST(ImageSetExport, Ubo2003ZipHoldsTheJpegsByName) {
    const auto out = test::tempDir("ubo") / "set.zip";
    ImageSetOptions options;
    options.format = ImageSetFormat::Ubo2003;
    options.type = ImageFileType::Jpeg;
    options.jpeg_quality = 100;
    const ImageSetResult result = writeImageSet(source(), options, out);
    EXPECT_EQ(result.bytes, std::filesystem::file_size(out));
    const auto names = zipEntryNames(out);
    ASSERT_EQ(names.size(), size_t(kN) * kN);
    const auto& d = source().directions;
    EXPECT_EQ(names.front(), imageSetName(options, d[0], d[0]));
    // No temporary folder is left beside the zip.
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(out.parent_path()), {}), 1);
    // A JPEG at quality 100 without chroma subsampling: the DCT quantization step is 1 per
    // coefficient, and the sharp edges of the empty corners ring by a few codes (4 measured
    // on this surface; 6 bounds it, where a missing sRGB encoding or swapped channels are off
    // by tens of codes).
    const auto dir = test::tempDir("ubo_files");
    int worst = 0;
    for (int v = 0; v < kN; v += 10) {
        const int l = (v * 7) % kN;
        const std::string name = imageSetName(options, d[size_t(v)], d[size_t(l)]);
        std::ofstream(dir / "one.jpg", std::ios::binary) << zipEntry(out, name);
        const auto codes = readCodes(dir / "one.jpg");
        const float* rgb = source().btf.image(v, l);
        for (size_t i = 0; i < codes.size(); ++i)
            worst = std::max(worst, std::abs(int(codes[i]) - int(srgbCode(rgb[i]))));
    }
    EXPECT_LE(worst, 6);
}

TEST(ImageSetExport, ZipsImportBackThroughBtfSynthsReader) {
    const auto dir = test::tempDir("import");
    ImageSetOptions exr;
    exr.type = ImageFileType::Exr;
    writeImageSet(source(), exr, dir / "exr.zip");
    const RawBtf from_exr = importImageSet(dir / "exr.zip");
    EXPECT_TRUE(from_exr.directions == source().btf.directions);  // the names give the set
    EXPECT_EQ(from_exr.rgb, source().btf.rgb);                    // EXR: every value exactly

    writeImageSet(source(), {}, dir / "png.zip");
    const RawBtf from_png = importImageSet(dir / "png.zip");
    ASSERT_EQ(from_png.rgb.size(), source().btf.rgb.size());
    double worst = 0.0;
    for (size_t i = 0; i < from_png.rgb.size(); ++i) {
        const double want = std::clamp(source().btf.rgb[i], 0.0f, 1.0f);
        worst = std::max(worst, std::abs(double(from_png.rgb[i]) - want));
    }
    // Half an 8-bit code in sRGB, carried through the decoding's steepest slope (2.4 / 1.055
    // at 1): 0.0045 in linear; 1e-6 for float. Highlights above 1 come back as 1.
    EXPECT_LE(worst, 2.4 / 1.055 * 0.5 / 255.0 + 1e-6);
}

TEST(ImageSetExport, RefusalsLeaveNothingBehind) {
    const auto dir = test::tempDir("refusals");
    EXPECT_NE(test::errorOf([&] {
                  writeImageSet(source(), {}, dir / "missing" / "set");
              }).find("folder " + (dir / "missing").string() + " does not exist"),
              std::string::npos);
    std::filesystem::create_directories(dir / "full");
    std::ofstream(dir / "full" / "keep.txt") << "mine";
    EXPECT_NE(test::errorOf([&] { writeImageSet(source(), {}, dir / "full"); }).find("exists"),
              std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(dir / "full" / "keep.txt"));
    ImageSetOptions bad;
    bad.format = ImageSetFormat::Ubo2003;  // with PNG: UBO2003 is JPEG only
    EXPECT_NE(test::errorOf([&] { writeImageSet(source(), bad, dir / "set"); }), "");
    // No temporary folder or partial set is left: the folder holds only "full".
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
}

}  // namespace
}  // namespace btf
