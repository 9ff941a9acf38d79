// --from-images (synth/import.h): an image set written here from a traced raw BTF (8-bit sRGB
// PNG, UTIA names) imports into a package whose BTF parts equal stage 2's output on the same
// 8-bit values exactly, and the original's within 8-bit quantization; the four refusals name
// the file.
#include "synth/import.h"
#include "core/directions.h"
#include "core/error.h"
#include "core/image.h"
#include "core/math.h"
#include "core/package.h"
#include "core/package_storage.h"
#include "core/scene.h"
#include "synth/cli.h"
#include "synth/raw_io.h"
#include "synth/stage2.h"
#include "synth/trace.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace btf {
namespace {

namespace fs = std::filesystem;

struct Original {
    Scene scene;
    RawBtf raw;  // as traced
};

// Tiled V-grooves (no empty border: coverage 1, as an image set has) at 16^2 in the
// UBO2003 set, Lambert 0.5 (values below 1: no clipping in 8 bits).
const Original& original() {
    static const Original o = [] {
        Original r;
        r.scene = loadScene(
            test::sourcePath("scenes/vgroove.json"),
            {"btf.spp=1", "height.size=32", "btf.resolution=16", "btf.directions=ubo2003-81"});
        TraceOptions options;
        options.progress = false;
        r.raw = traceBtf(r.scene, options);
        return r;
    }();
    return o;
}

std::string utiaName(const DirectionSet& set, int view, int light, const char* extension) {
    const Direction v = set.direction(view), l = set.direction(light);
    char name[64];
    std::snprintf(name, sizeof(name), "tl%03d_pl%03d_tv%03d_pv%03d.%s",
                  int(std::lround(degrees(l.theta))), int(std::lround(degrees(l.phi))),
                  int(std::lround(degrees(v.theta))), int(std::lround(degrees(v.phi))), extension);
    return name;
}

void writePng(const fs::path& file, const float* rgb, int r, RawBtf* decoded, int view, int light) {
    std::vector<unsigned char> codes(size_t(r) * r * 3);
    for (size_t i = 0; i < codes.size(); ++i) {
        codes[i] = (unsigned char)std::lround(srgbEncode(rgb[i]) * 255.0f);
        if (decoded) decoded->image(view, light)[i] = srgb8Value(codes[i]);
    }
    auto out = OIIO::ImageOutput::create(file.string());
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open(file.string(), OIIO::ImageSpec(r, r, 3, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, codes.data()));
    ASSERT_TRUE(out->close());
}

// The whole set into `folder`; the decoded codes into `decoded` when given.
fs::path writeSet(const std::string& name, RawBtf* decoded) {
    const fs::path folder = test::tempDir("import_" + name);
    const RawBtf& raw = original().raw;
    for (int v = 0; v < raw.count(); ++v)
        for (int l = 0; l < raw.count(); ++l)
            writePng(folder / utiaName(raw.directions, v, l, "png"), raw.image(v, l),
                     raw.resolution, decoded, v, l);
    return folder;
}

std::string importError(const fs::path& folder) {
    SynthArguments a;
    a.from_images = folder.string();
    a.output = (test::tempDir("import_out") / "refused.btf.exr").string();
    const nlohmann::json stats = runScene(a);
    return stats["error"].is_null() ? "" : stats["error"].get<std::string>();
}

// Stage 2 run here on `quantized` (the values the import decoded) must give the imported
// package's BTF parts bit for bit.
void expectStage2Of(const RawBtf& quantized, const Scene& scene, const std::string& dir,
                    const Package& got) {
    const fs::path same = test::tempDir(dir) / "quantized.btf.exr";
    Stage2Options options;
    options.measure_errors = false;
    runStage2(quantized, scene, same, options);
    const Package expected = readPackage(same);
    EXPECT_EQ(got.eigen.data, expected.eigen.data);
    EXPECT_EQ(got.weight.data, expected.weight.data);
    EXPECT_EQ(got.mean.data, expected.mean.data);
}

TEST(Import, ImageSetRoundTripsThroughStageTwo) {
    const Original& o = original();
    RawBtf quantized = o.raw;  // the 8-bit sRGB codes of the written images, decoded
    const fs::path folder = writeSet("roundtrip", &quantized);
    const fs::path imported = test::tempDir("import_out") / "imported.btf.exr";
    ASSERT_EQ(runSynth({"--from-images", folder.string(), "-o", imported.string(), "-q"}), 0);
    const Package got = readPackage(imported);
    EXPECT_EQ(got.info.directionSet(), DirectionSet::ubo2003());
    EXPECT_EQ(got.info.resolution, 16);

    // Stage 2 on the same 8-bit values: the BTF parts are the same bits.
    expectStage2Of(quantized, o.scene, "import_out", got);

    // The original's stage 2 output: apart by what 8 bits lose. The reconstructions differ by
    // the quantization noise as the truncated PCA passes it on: its RMS is at most the noise's
    // (a projection does not lengthen it), doubled for the basis that moves with the noise.
    const fs::path first = test::tempDir("import_out") / "original.btf.exr";
    Stage2Options options;
    options.measure_errors = false;
    runStage2(o.raw, o.scene, first, options);
    const Package reference = readPackage(first);
    double noise = 0.0, apart = 0.0, count = 0.0;
    for (size_t i = 0; i < o.raw.rgb.size(); ++i) {
        const double d = double(o.raw.rgb[i]) - double(quantized.rgb[i]);
        noise += d * d;
    }
    noise = std::sqrt(noise / double(o.raw.rgb.size()));
    for (int view : {0, 7, 30, 60, 80})
        for (int light : {0, 12, 40, 75}) {
            const Image a = reconstructImage(got, view, light),
                        b = reconstructImage(reference, view, light);
            for (size_t i = 0; i < a.data.size(); ++i) {
                const double d = double(a.data[i]) - double(b.data[i]);
                apart += d * d;
                count += 1.0;
            }
        }
    apart = std::sqrt(apart / count);
    std::printf("8-bit noise RMS %.3g, reconstructions apart RMS %.3g\n", noise, apart);
    EXPECT_GT(noise, 0.0);
    EXPECT_LE(apart, 2.0 * noise + 1e-6);  // 1e-6: float noise of the two reconstructions
}

TEST(Import, RefusalsNameTheFile) {
    const fs::path folder = writeSet("refusals", nullptr);
    const DirectionSet& set = original().raw.directions;
    const fs::path missing = folder / utiaName(set, 5, 9, "png");
    const fs::path moved = test::tempDir("import_moved") / missing.filename();
    fs::rename(missing, moved);
    EXPECT_NE(importError(folder).find("missing the image of tl"), std::string::npos)
        << importError(folder);
    fs::rename(moved, missing);

    // The pole with another phi: the same direction twice.
    const fs::path twin = folder / "tl000_pl090_tv015_pv000.png";
    fs::copy_file(folder / "tl000_pl000_tv015_pv000.png", twin);
    EXPECT_NE(importError(folder).find("tl000_pl090_tv015_pv000.png"), std::string::npos);
    fs::remove(twin);

    const fs::path odd = folder / "notes.txt";
    std::FILE* f = std::fopen(odd.c_str(), "w");
    std::fclose(f);
    EXPECT_NE(importError(folder).find("notes.txt: unknown naming"), std::string::npos);
    fs::remove(odd);

    const fs::path resized = folder / utiaName(set, 3, 4, "png");
    std::vector<float> small(8 * 8 * 3, 0.25f);
    writePng(resized, small.data(), 8, nullptr, 0, 0);
    const std::string error = importError(folder);
    EXPECT_NE(error.find(resized.filename().string()), std::string::npos) << error;
    EXPECT_NE(error.find("8 x 8 pixels"), std::string::npos) << error;
}

// The original raw BTF through `btf-export --format FORMAT -o OUT` (extra flags in `more`),
// imported back by btf-synth --from-images.
Package exportAndImport(const std::string& name, const std::string& format, const std::string& out,
                        const std::string& more = "") {
    const Original& o = original();
    const fs::path dir = test::tempDir("import_" + name);
    writeRawBtf(dir / "vg.raw.exr", o.raw, {o.scene.json.dump(), 0});
    const fs::path set = dir / out;
    EXPECT_EQ(test::runCommand(test::binPath("btf-export").string() + " " +
                               (dir / "vg.raw.exr").string() + " --format " + format + more +
                               " -o " + set.string() + " 2>/dev/null"),
              0);
    const fs::path imported = dir / "imported.btf.exr";
    EXPECT_EQ(runSynth({"--from-images", set.string(), "-o", imported.string(), "-q"}), 0);
    return readPackage(imported);
}

// The original's stage 2 output.
Package originalPackage(const std::string& name) {
    const Original& o = original();
    const fs::path first = test::tempDir("import_" + name) / "original.btf.exr";
    Stage2Options options;
    options.measure_errors = false;
    runStage2(o.raw, o.scene, first, options);
    return readPackage(first);
}

double meanRelativeRms(const Package& got, const Package& reference) {
    double error = 0.0, power = 0.0;
    for (size_t i = 0; i < got.mean.data.size(); ++i) {
        const double d = double(got.mean.data[i]) - double(reference.mean.data[i]);
        error += d * d;
        power += double(reference.mean.data[i]) * reference.mean.data[i];
    }
    return std::sqrt(error / power);
}

// The UBO2003 zip btf-export writes (JPEG, quality 95) imports back: the same set and size,
// the mean ABRDF within what JPEG and 8 bits lose.
TEST(Import, Ubo2003ZipFromBtfExportImports) {
    const Package got = exportAndImport("zip", "ubo2003", "vg.zip");
    EXPECT_EQ(got.info.directionSet(), DirectionSet::ubo2003());
    EXPECT_EQ(got.info.resolution, 16);
    const double error = meanRelativeRms(got, originalPackage("zip"));
    std::printf("zip import: mean ABRDF relative RMS %.3g\n", error);
    // JPEG at quality 95 of smooth 16 x 16 images, averaged into the mean: well under 1%.
    EXPECT_LT(error, 0.01);
}

// The UTIA PNG folder btf-export writes (one folder per view, tv%03d_pv%03d/) imports back:
// the package is stage 2's on the 8-bit codes of the original, bit for bit, and the mean
// ABRDF is the original's within what 8 bits lose.
TEST(Import, UtiaViewFoldersFromBtfExportImport) {
    const Package got = exportAndImport("utia_folder", "utia", "vg-utia");
    EXPECT_EQ(got.info.directionSet(), DirectionSet::ubo2003());
    EXPECT_EQ(got.info.resolution, 16);

    const Original& o = original();
    RawBtf quantized = o.raw;  // btf-export's PNG codes: sRGB, rounded to nearest
    for (float& v : quantized.rgb)
        v = srgb8Value((unsigned char)std::lround(srgbEncode(v) * 255.0f));
    expectStage2Of(quantized, o.scene, "import_utia_folder", got);

    const double error = meanRelativeRms(got, originalPackage("utia_folder"));
    std::printf("UTIA folder import: mean ABRDF relative RMS %.3g\n", error);
    // Half an 8-bit sRGB code at most per value, relatively largest at the darkest values; the
    // same bound as the zip's, which has JPEG's loss on top.
    EXPECT_LT(error, 0.01);
}

// View folders: an image beside them, a folder inside one, or an image in another view's
// folder is one line naming the file.
TEST(Import, ViewFolderLayoutRefusalsNameTheFile) {
    const Original& o = original();
    const fs::path dir = test::tempDir("import_layout");
    writeRawBtf(dir / "vg.raw.exr", o.raw, {o.scene.json.dump(), 0});
    const fs::path set = dir / "set";
    ASSERT_EQ(test::runCommand(test::binPath("btf-export").string() + " " +
                               (dir / "vg.raw.exr").string() + " --format utia -o " + set.string() +
                               " 2>/dev/null"),
              0);
    ASSERT_EQ(importError(set), "");
    const std::string image = "tl015_pl000_tv030_pv060.png";
    const fs::path inside = set / "tv030_pv060" / image;
    ASSERT_TRUE(fs::exists(inside));

    fs::copy_file(inside, set / image);  // beside the view folders
    std::string error = importError(set);
    EXPECT_NE(error.find(": " + image + ": an image beside view folders"), std::string::npos)
        << error;
    fs::remove(set / image);

    fs::create_directories(set / "tv030_pv060" / "deeper");
    error = importError(set);
    EXPECT_NE(error.find("tv030_pv060/deeper: a folder inside a view folder"), std::string::npos)
        << error;
    fs::remove(set / "tv030_pv060" / "deeper");

    fs::rename(inside, set / "tv030_pv000" / image);  // in another view's folder
    error = importError(set);
    EXPECT_NE(error.find("tv030_pv000/" + image + ": its view is not the view of its folder"),
              std::string::npos)
        << error;
}

// Without --height the package has no surface (btf:surface "none"): btf-view renders BTF mode
// and refuses relief in one line; --height FILE gives it that surface.
TEST(Import, HeightGivesTheSurface) {
    const fs::path folder = writeSet("height", nullptr);
    const fs::path dir = test::tempDir("import_height_out");
    const fs::path flat = dir / "flat.btf.exr", relief = dir / "relief.btf.exr";
    ASSERT_EQ(runSynth({"--from-images", folder.string(), "-o", flat.string(), "-q"}), 0);
    const PackageInfo none = readPackage(flat, PackageParts::Surface).info;
    EXPECT_FALSE(none.surface);
    EXPECT_EQ(none.depth, 0.0f);

    Image height(32, 32, 1);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) height.at(x, y, 0) = float(x + y) / 62.0f;
    writeImage(dir / "height.exr", height);
    ASSERT_EQ(runSynth({"--from-images", folder.string(), "--height", (dir / "height.exr").string(),
                        "-o", relief.string(), "-q"}),
              0);
    const PackageInfo some = readPackage(relief, PackageParts::Surface).info;
    EXPECT_TRUE(some.surface);
    EXPECT_GT(some.depth, 0.0f);

    const std::string view = test::binPath("btf-view").string() + " --headless --size 16x16 ";
    std::string output;
    EXPECT_NE(
        test::runCommand(
            view + flat.string() + " --mode relief -o " + (dir / "relief.png").string(), &output),
        0);
    EXPECT_NE(output.find("--mode relief: relief is unavailable: the package has no surface"),
              std::string::npos)
        << output;
    EXPECT_EQ(
        test::runCommand(view + flat.string() + " -o " + (dir / "mixed.png").string(), &output), 0)
        << output;
    EXPECT_NE(output.find("; rendering BTF mode"), std::string::npos) << output;
    EXPECT_EQ(
        test::runCommand(
            view + relief.string() + " --mode relief -o " + (dir / "relief.png").string(), &output),
        0)
        << output;
}

TEST(Import, AnglesFormKnownOrDefinedSets) {
    std::vector<std::pair<int, int>> angles;
    for (const Direction& d : DirectionSet::thesis().directions())
        angles.emplace_back(int(std::lround(degrees(d.theta))), int(std::lround(degrees(d.phi))));
    EXPECT_TRUE(directionSetFromAngles(angles).isThesis());
    // Two rings the names define themselves.
    angles = {{0, 0}};
    for (int j = 0; j < 8; ++j) angles.emplace_back(40, 10 + 45 * j);
    const DirectionSet mine = directionSetFromAngles(angles);
    EXPECT_EQ(mine.count(), 9);
    EXPECT_EQ(mine.rings()[1].phi_offset_degrees, 10.0f);
    angles.back().second += 7;  // no longer equally spaced
    EXPECT_THROW(directionSetFromAngles(angles), Error);
}

}  // namespace
}  // namespace btf
