// The package file (core/package.h): bit-exact round trip, the reader's refusals, the layout
// against the compressed BTF, and the stage-2 entry points (synth/stage2.h).
#include "core/package.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/log.h"
#include "core/package_internal.h"
#include "core/ycbcr.h"
#include "synth/compress.h"
#include "synth/pack.h"
#include "synth/raw_io.h"
#include "synth/stage2.h"
#include "synth/synthetic_btf.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <optional>
#include <random>

using namespace btf;
namespace fs = std::filesystem;

namespace {

Scene makeScene(int size, MeanMode mean = MeanMode::Direct) {
    Scene s;
    s.name = "package-test";
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    s.height = Image(size, size, 1);
    for (float& h : s.height.data) h = unit(rng);
    s.depth = 0.1f;
    s.ambient.image = Image(1, 1, 3, 0.02f);
    s.diffuse.image = Image(size, size, 4);
    for (float& v : s.diffuse.image.data) v = unit(rng);
    s.specular.image = Image(1, 1, 4);
    s.specular.image.data = {0.04f, 0.04f, 0.04f, 0.3f};
    s.diffuse_model = DiffuseModel::OrenNayar;
    s.specular_model = SpecularModel::CookTorrance;
    s.btf.resolution = 16;
    s.btf.components = {6, 2, 2};
    s.btf.mean = mean;
    s.btf.seed = 12345678901234ULL;  // beyond 32 bits: the header keeps all 64
    s.json = {{"version", 1}, {"name", s.name}, {"note", "built in code"}};
    return s;
}

struct Fixture {
    RawBtf raw;
    CompressedBtf btf;
    Package package;
};

const Fixture& fixture(MeanMode mean = MeanMode::Direct) {
    static Fixture direct, fit;
    Fixture& f = mean == MeanMode::Fit ? fit : direct;
    if (f.raw.resolution == 0) {
        setLogLevel(LogLevel::Quiet);
        const Scene scene = makeScene(20, mean);
        f.raw = syntheticSurfaceBtf(16, 0.1f, 3);
        f.btf = compressBtf(f.raw, scene.btf);
        f.package = packBtf(f.btf, scene);
    }
    return f;
}

bool sameBits(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && a.channels == b.channels &&
           a.data.size() == b.data.size() &&
           std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0;
}

// Rewrites a package file part by part through OpenImageIO, letting `edit` change the specs
// and pixels first: the way to make the broken files the reader must refuse.
struct RawPart {
    OIIO::ImageSpec spec;
    std::vector<float> pixels;
};
void rewrite(const fs::path& from, const fs::path& to,
             const std::function<void(std::vector<RawPart>&)>& edit) {
    auto in = OIIO::ImageInput::open(from.string());
    ASSERT_TRUE(in);
    std::vector<RawPart> parts;
    for (int s = 0; in->seek_subimage(s, 0); ++s) {
        RawPart part{in->spec(), {}};
        part.pixels.resize(size_t(part.spec.width) * part.spec.height * part.spec.nchannels);
        ASSERT_TRUE(in->read_image(s, 0, 0, part.spec.nchannels, OIIO::TypeDesc::FLOAT,
                                   part.pixels.data()));
        parts.push_back(std::move(part));
    }
    in.reset();
    edit(parts);
    std::vector<OIIO::ImageSpec> specs;
    for (const RawPart& p : parts) specs.push_back(p.spec);
    auto out = OIIO::ImageOutput::create(to.string());
    ASSERT_TRUE(out->open(to.string(), int(specs.size()), specs.data())) << out->geterror();
    for (size_t i = 0; i < parts.size(); ++i) {
        if (i > 0) {
            ASSERT_TRUE(out->open(to.string(), specs[i], OIIO::ImageOutput::AppendSubimage));
        }
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, parts[i].pixels.data()))
            << out->geterror();
    }
    ASSERT_TRUE(out->close());
}

RawPart& part(std::vector<RawPart>& parts, const std::string& name) {
    for (RawPart& p : parts)
        if (p.spec.get_string_attribute("oiio:subimagename") == name) return p;
    throw std::runtime_error("no part " + name);
}

// readPackage must throw one line naming the file and containing `needle`.
void expectRefusal(const fs::path& file, const std::string& needle) {
    try {
        readPackage(file);
        ADD_FAILURE() << file << " was accepted, expected an error about '" << needle << "'";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find(needle), std::string::npos) << message;
        EXPECT_NE(message.find(file.string()), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    }
}

}  // namespace

TEST(Package, RoundTripIsBitExact) {
    for (MeanMode mean : {MeanMode::Direct, MeanMode::Fit}) {
        const Package& p = fixture(mean).package;
        const fs::path dir = test::tempDir(mean == MeanMode::Fit ? "package-fit" : "package");
        const fs::path file = dir / "test.btf.exr";
        writePackage(file, p);
        const Package q = readPackage(file);
        EXPECT_TRUE(sameBits(p.eigen, q.eigen));
        EXPECT_TRUE(sameBits(p.weight, q.weight));
        EXPECT_TRUE(sameBits(p.mean, q.mean));
        EXPECT_TRUE(sameBits(p.index, q.index));
        EXPECT_TRUE(sameBits(p.index_weight, q.index_weight));
        EXPECT_TRUE(sameBits(p.projection, q.projection));
        EXPECT_TRUE(sameBits(p.relief, q.relief));
        EXPECT_TRUE(sameBits(p.ambient, q.ambient));
        EXPECT_TRUE(sameBits(p.diffuse, q.diffuse));
        EXPECT_TRUE(sameBits(p.specular, q.specular));
        ASSERT_EQ(p.mean_fit.has_value(), mean == MeanMode::Fit);
        ASSERT_EQ(q.mean_fit.has_value(), p.mean_fit.has_value());
        if (p.mean_fit) {
            EXPECT_EQ(std::memcmp(&*p.mean_fit, &*q.mean_fit, sizeof(MeanFit)), 0);
        }
        const PackageInfo &a = p.info, &b = q.info;
        EXPECT_EQ(a.resolution, b.resolution);
        EXPECT_EQ(a.level_sizes, b.level_sizes);
        EXPECT_EQ(a.components, b.components);
        EXPECT_EQ(a.requested_components, b.requested_components);
        EXPECT_EQ(a.level_components, b.level_components);
        EXPECT_EQ(a.border, b.border);
        EXPECT_EQ(a.mean, b.mean);
        EXPECT_EQ(a.scene_json, b.scene_json);
        EXPECT_EQ(a.seed, b.seed);
        EXPECT_EQ(b.seed, 12345678901234ULL);
        EXPECT_EQ(a.depth, b.depth);
        EXPECT_EQ(a.tiled, b.tiled);
        EXPECT_EQ(a.diffuse_model, b.diffuse_model);
        EXPECT_EQ(a.specular_model, b.specular_model);
        EXPECT_EQ(b.diffuse_model, DiffuseModel::OrenNayar);
        EXPECT_EQ(a.impute_passes, b.impute_passes);
        EXPECT_EQ(a.base_shape, b.base_shape);
        EXPECT_EQ(a.base_params, b.base_params);
        // Nothing but the package is left in the folder (the write was atomic).
        EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
    }
}

TEST(Package, LayoutHoldsTheCompressedBtf) {
    const Fixture& f = fixture();
    const Package& p = f.package;
    const PackageLayout layout = packageLayout(p.info.level_sizes, p.info.components);
    EXPECT_EQ(p.info.level_sizes, (std::vector<int>{16, 8, 4}));
    // 6/2/2 -> groups Y 2, Cb 1, Cr 1: eigen map 3 levels x 4 groups of 81 x 81 texels.
    EXPECT_EQ(layout.groups, 4);
    EXPECT_EQ(p.eigen.width, 81 * 3);
    EXPECT_EQ(p.eigen.height, 81 * 4);
    // Weight map: level 0 strip 4 x 16 wide, then levels 1 and 2 (8 + 4) x 4 below.
    EXPECT_EQ(p.weight.width, 4 * 16);
    EXPECT_EQ(p.weight.height, 16 + 8);
    EXPECT_EQ(layout.weightTileOrigin(1, 0), glm::ivec2(0, 16));
    EXPECT_EQ(layout.weightTileOrigin(2, 1), glm::ivec2(4 * 8 + 4, 16));
    for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) {
            const ChannelBasis& b = f.btf.levels[k][c];
            for (int j = 0; j < p.info.components[c]; ++j) {
                for (int view : {0, 40, 80})
                    for (int light : {0, 13, 80}) {
                        const float expected =
                            j < b.components() ? b.eigen(view * 81 + light, j) : 0.0f;
                        ASSERT_EQ(eigenValue(p, layout, k, c, j, view, light), expected);
                    }
                const int s = p.info.level_sizes[k];
                for (int y = 0; y < s; y += 3)
                    for (int x = 0; x < s; x += 2) {
                        const float expected = j < b.components() ? b.weights(y * s + x, j) : 0.0f;
                        ASSERT_EQ(weightValue(p, layout, k, c, j, x, y), expected);
                    }
            }
        }
    // The package's reconstruction equals the compressed BTF's (different summation order:
    // 1e-5 of values below ~1).
    std::vector<float> ycc(16 * 16 * 3);
    for (auto [view, light] : {std::pair{0, 0}, std::pair{33, 70}, std::pair{80, 5}}) {
        reconstructYCbCr(f.btf, view, light, ycc.data());
        const Image rgb = reconstructImage(p, view, light);
        for (int i = 0; i < 256; ++i) {
            const glm::vec3 expected =
                ycbcrToRgb(glm::vec3(ycc[3 * i], ycc[3 * i + 1], ycc[3 * i + 2]));
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(rgb.data[3 * i + c], expected[c], 1e-5f);
        }
    }
    // Projection map: view 0 is the identity on the top face.
    EXPECT_EQ(p.projection.at(0, 0, 0), 1.0f);  // sx
    EXPECT_EQ(p.projection.at(0, 0, 2), 0.0f);  // tx
    // Sizes as uploaded (float storage): 32-bit float, except the relief map's two uploaded
    // channels (height, cone ratio) and the 8-bit direction indices.
    size_t total = 0;
    for (const auto& [name, bytes] : packagePartBytes(p)) total += bytes;
    EXPECT_EQ(total,
              (p.eigen.data.size() + p.weight.data.size() + p.mean.data.size() +
               p.index_weight.data.size() + p.projection.data.size() + p.relief.texelCount() * 2 +
               p.ambient.data.size() + p.diffuse.data.size() + p.specular.data.size()) *
                      sizeof(float) +
                  p.index.data.size());
}

TEST(Package, ReaderRefusesBrokenFiles) {
    const fs::path dir = test::tempDir("package-refusals");
    const fs::path good = dir / "good.btf.exr";
    writePackage(good, fixture().package);
    ASSERT_NO_THROW(readPackage(good));
    int n = 0;
    const auto broken = [&](const std::function<void(std::vector<RawPart>&)>& edit) {
        const fs::path file = dir / ("broken" + std::to_string(n++) + ".btf.exr");
        rewrite(good, file, edit);
        return file;
    };
    // The rewrite itself keeps the file valid.
    expectRefusal(dir / "absent.btf.exr", "no such file");
    ASSERT_NO_THROW(readPackage(broken([](std::vector<RawPart>&) {})));

    // Truncated: by one byte, in the middle of the pixel data, inside the headers.
    const uintmax_t size = fs::file_size(good);
    for (uintmax_t length : {size - 1, size * 6 / 10, uintmax_t(200)}) {
        const fs::path cut = dir / ("cut" + std::to_string(length) + ".btf.exr");
        fs::copy_file(good, cut);
        fs::resize_file(cut, length);
        try {
            readPackage(cut);
            ADD_FAILURE() << "a truncated file was accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(cut.string()), std::string::npos);
            EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
        }
    }
    // Not an EXR.
    {
        const fs::path text = dir / "text.btf.exr";
        std::ofstream(text) << "not an image\n";
        expectRefusal(text, "cannot open");
    }
    // Missing and wrong attributes.
    expectRefusal(broken([](auto& parts) { parts[0].spec.erase_attribute("btf:components"); }),
                  "missing attribute btf:components");
    expectRefusal(broken([](auto& parts) { parts[0].spec.attribute("btf:format_version", 3); }),
                  "btf:format_version is 3");
    expectRefusal(broken([](auto& parts) { parts[0].spec.attribute("btf:levels", 4); }),
                  "btf:levels is 4");
    expectRefusal(broken([](auto& parts) { parts[0].spec.attribute("btf:resolution", 32); }),
                  "btf:resolution 32");
    expectRefusal(broken([](auto& parts) { parts[0].spec.attribute("btf:resolution", "16"); }),
                  "btf:resolution has type string");
    expectRefusal(broken([](auto& parts) { parts[0].spec.attribute("btf:components", "6,2,x"); }),
                  "btf:components");
    expectRefusal(broken([](auto& parts) { parts[0].spec.attribute("btf:components", "7,2,2"); }),
                  "btf:components");
    expectRefusal(broken([](auto& parts) { parts[0].spec.attribute("btf:border", "blurry"); }),
                  "btf:border");
    expectRefusal(broken([](auto& parts) { parts[0].spec.attribute("btf:directions", "other"); }),
                  "btf:directions");
    expectRefusal(broken([](auto& parts) { parts[0].spec.attribute("btf:mean", "fit"); }),
                  "mean_fit");
    // Parts: one the wrong size (all sizes follow from the attributes), a missing one, an
    // unknown one, the wrong channels, a non-finite texel, an index that is no direction.
    expectRefusal(broken([](auto& parts) {
                      RawPart& e = part(parts, "eigen");
                      e.spec.width -= 81;
                      e.pixels.resize(size_t(e.spec.width) * e.spec.height * 4);
                  }),
                  "part 'eigen' is 162x324");
    expectRefusal(broken([](auto& parts) {
                      RawPart& w = part(parts, "weight");
                      w.spec.height -= 1;
                      w.pixels.resize(size_t(w.spec.width) * w.spec.height * 4);
                  }),
                  "part 'weight'");
    expectRefusal(broken([](auto& parts) {
                      parts.erase(std::find_if(parts.begin(), parts.end(), [](const RawPart& p) {
                          return p.spec.get_string_attribute("oiio:subimagename") == "projection";
                      }));
                  }),
                  "missing part 'projection'");
    expectRefusal(broken([](auto& parts) {
                      part(parts, "relief").spec.attribute("oiio:subimagename", "extra");
                  }),
                  "unexpected part");
    expectRefusal(broken([](auto& parts) {
                      RawPart& m = part(parts, "mean");
                      m.spec.nchannels = 4;
                      m.spec.channelnames.push_back("A");
                      m.pixels.resize(size_t(81) * 81 * 4);
                  }),
                  "part 'mean'");
    expectRefusal(broken([](auto& parts) { part(parts, "weight").pixels[5] = std::nanf(""); }),
                  "non-finite");
    expectRefusal(broken([](auto& parts) { part(parts, "index").pixels[7] = 81.0f; }),
                  "not a direction index");
}

TEST(Package, WriterRefusesAnInvalidPackageAndLeavesNoFile) {
    const fs::path dir = test::tempDir("package-invalid");
    Package p = fixture().package;
    p.weight = Image(3, 3, 4);
    EXPECT_THROW(writePackage(dir / "bad.btf.exr", p), Error);
    p = fixture().package;
    p.diffuse.data[0] = INFINITY;
    EXPECT_THROW(writePackage(dir / "bad.btf.exr", p), Error);
    EXPECT_TRUE(fs::is_empty(dir));
}

// The writer (core/package_write.cpp, OpenEXR's library) makes the file OpenImageIO's EXR
// writer made before it (README, "Package file"): scan lines, ZIP, channels R, G, B, A as the
// part has them, data windows at the origin in one display window, each part's name and
// btf:encoding, the header's attributes on part 0 with their types; and no time stamp, so
// the same package is the same bytes.
TEST(Package, TheFileKeepsItsLayoutAndTheSamePackageGivesTheSameBytes) {
    const fs::path dir = test::tempDir("package-layout");
    const Package& p = fixture().package;
    // Its ZIP blocks compressed by the calling thread alone, then by OpenEXR's pool.
    tbb::task_arena one(1), two(2);
    one.execute([&] { writePackage(dir / "a.btf.exr", p); });
    two.execute([&] { writePackage(dir / "b.btf.exr", p); });
    EXPECT_EQ(test::readFile(dir / "a.btf.exr"), test::readFile(dir / "b.btf.exr"));

    auto in = OIIO::ImageInput::open((dir / "a.btf.exr").string());
    ASSERT_TRUE(in) << OIIO::geterror();
    Image fit_image;
    if (p.mean_fit) fit_image = meanFitImage(*p.mean_fit);
    std::vector<std::pair<std::string, const Image*>> parts;
    for (const auto& part : partsOf(p, &fit_image))
        if (storedInFile(p.info, part.first)) parts.push_back(part);
    int full_w = 1, full_h = 1;
    for (const auto& [name, image] : parts) {
        full_w = std::max(full_w, image->width);
        full_h = std::max(full_h, image->height);
    }
    int tallest = 0;
    for (size_t s = 0; s < parts.size(); ++s) {
        ASSERT_TRUE(in->seek_subimage(int(s), 0)) << parts[s].first;
        const OIIO::ImageSpec& spec = in->spec();
        tallest = std::max(tallest, spec.height);
        const std::string name = parts[s].first;
        EXPECT_EQ(spec.get_string_attribute("oiio:subimagename"), name);
        EXPECT_EQ(spec.get_string_attribute("compression"), "zip") << name;
        EXPECT_EQ(spec.tile_width, 0) << name;  // scan lines
        EXPECT_EQ(spec.x, 0) << name;
        EXPECT_EQ(spec.y, 0) << name;
        EXPECT_EQ(spec.full_x, 0) << name;
        EXPECT_EQ(spec.full_width, full_w) << name;
        EXPECT_EQ(spec.full_height, full_h) << name;
        EXPECT_FALSE(spec.get_string_attribute("btf:encoding").empty()) << name;
        EXPECT_EQ(spec.find_attribute("DateTime"), nullptr) << name;
        const char* rgba[] = {"R", "G", "B", "A"};
        for (int c = 0; c < spec.nchannels; ++c) EXPECT_EQ(spec.channelnames[size_t(c)], rgba[c]);
    }
    // A ZIP block holds 16 scan lines: a taller part has several for the pool to share, so
    // the byte comparison above covers the threaded write.
    EXPECT_GT(tallest, 16);
    ASSERT_TRUE(in->seek_subimage(0, 0));
    const OIIO::ImageSpec& head = in->spec();
    const auto type = [&](const char* attribute) {
        const OIIO::ParamValue* v = head.find_attribute(attribute);
        return v ? v->type() : OIIO::TypeDesc::UNKNOWN;
    };
    EXPECT_EQ(type("btf:format_version"), OIIO::TypeDesc::INT);
    EXPECT_EQ(type("btf:resolution"), OIIO::TypeDesc::INT);
    EXPECT_EQ(type("btf:levels"), OIIO::TypeDesc::INT);
    EXPECT_EQ(type("btf:shadows"), OIIO::TypeDesc::INT);
    EXPECT_EQ(type("btf:tiled"), OIIO::TypeDesc::INT);
    EXPECT_EQ(type("btf:depth"), OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(type("btf:light_intensity"), OIIO::TypeDesc::FLOAT);
    for (const char* text : {"btf:storage", "btf:directions", "btf:level_sizes", "btf:components",
                             "btf:level_components", "btf:border", "btf:mean", "btf:scene",
                             "btf:seed", "btf:diffuse_model", "btf:base_params"})
        EXPECT_EQ(type(text), OIIO::TypeDesc::STRING) << text;
}

TEST(Package, OiiotoolShowsTheAttributes) {
    std::string output;
    if (test::runCommand("oiiotool --version", &output) != 0)
        GTEST_SKIP() << "oiiotool not installed (package openimageio-tools)";
    const fs::path file = test::tempDir("package-oiiotool") / "x.btf.exr";
    writePackage(file, fixture().package);
    ASSERT_EQ(test::runCommand("oiiotool --info -v " + file.string(), &output), 0) << output;
    EXPECT_NE(output.find("btf:format_version"), std::string::npos) << output;
    EXPECT_NE(output.find("btf:level_components"), std::string::npos);
    EXPECT_NE(output.find("specular"), std::string::npos);  // the last part's name
}

TEST(Package, Stage2FromRawWritesAReadablePackage) {
    setLogLevel(LogLevel::Quiet);
    const fs::path dir = test::tempDir("package-stage2");
    const Scene scene = makeScene(20, MeanMode::Fit);
    const RawBtf& raw = fixture().raw;
    writeRawBtf(dir / "raw.exr", raw);
    const nlohmann::json stats = runStage2FromRaw(dir / "raw.exr", scene, dir / "out.btf.exr");
    const Package p = readPackage(dir / "out.btf.exr");
    EXPECT_EQ(p.info.mean, MeanMode::Fit);
    EXPECT_TRUE(p.mean_fit.has_value());
    EXPECT_TRUE(stats.contains("compress"));
    EXPECT_TRUE(stats["compress"].contains("rgb_mse"));
    EXPECT_TRUE(stats["compress"].contains("rgb_mse_fitted_mean"));
    EXPECT_TRUE(stats["seconds"].contains("read_raw"));
    EXPECT_GT(stats["texture_bytes"]["total"].get<double>(), 0.0);
    // In-memory and from-file runs agree bit for bit.
    const nlohmann::json direct = runStage2(raw, scene, dir / "direct.btf.exr");
    EXPECT_TRUE(sameBits(readPackage(dir / "direct.btf.exr").eigen, p.eigen));
    EXPECT_EQ(direct["compress"]["rgb_mse"], stats["compress"]["rgb_mse"]);
    // A raw BTF of another resolution than the scene's is refused, naming both.
    Scene other = scene;
    other.btf.resolution = 32;
    try {
        runStage2FromRaw(dir / "raw.exr", other, dir / "never.btf.exr");
        FAIL() << "resolution mismatch accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("resolution 16"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "never.btf.exr"));
}

TEST(Package, NoComponentsAtAllStillMakesAValidPackage) {
    // components 0/0/0: mean only. EXR has no empty images, so the maps are 1 x 1 zeros.
    setLogLevel(LogLevel::Quiet);
    Scene scene = makeScene(8);
    scene.btf.components = {0, 0, 0};
    const CompressedBtf btf = compressBtf(fixture().raw, scene.btf);
    const Package p = packBtf(btf, scene);
    EXPECT_EQ(p.eigen.width, 1);
    EXPECT_EQ(p.weight.height, 1);
    const fs::path file = test::tempDir("package-empty") / "mean-only.btf.exr";
    writePackage(file, p);
    const Package q = readPackage(file);
    EXPECT_EQ(q.info.components, (std::array<int, 3>{0, 0, 0}));
    EXPECT_TRUE(sameBits(p.mean, q.mean));
    // The reconstruction is the mean alone, for every pixel.
    const Image image = reconstructImage(q, 3, 50);
    const glm::vec3 mu = ycbcrToRgb(meanValue(q, 3, 50));
    EXPECT_NEAR(image.at(5, 7, 0), mu.x, 1e-6f);  // one float conversion
}

namespace {

// The fixture's package rewritten by `edit`, and what readPackage says of it.
struct Edited {
    fs::path file;
    std::optional<std::string> error;  // readPackage's message, if it refused
};

Edited readEdited(const fs::path& dir, const std::string& name,
                  const std::function<void(std::vector<RawPart>&)>& edit) {
    const fs::path good = dir / "good.btf.exr";
    if (!fs::exists(good)) writePackage(good, fixture().package);
    Edited out{dir / (name + ".btf.exr"), std::nullopt};
    rewrite(good, out.file, edit);
    try {
        readPackage(out.file);
    } catch (const Error& e) {
        out.error = e.what();
        EXPECT_EQ(out.error->find('\n'), std::string::npos) << "not one line: " << *out.error;
    }
    return out;
}

}  // namespace

TEST(Package, PackagesWithoutBaseAttributesReadWithTheirSceneBase) {
    const fs::path dir = test::tempDir("package-legacy-base");
    // A package from before btf:base_shape: no base attributes, a scene without "base".
    const Edited plane = readEdited(dir, "plane", [](auto& parts) {
        parts[0].spec.erase_attribute("btf:base_shape");
        parts[0].spec.erase_attribute("btf:base_params");
    });
    ASSERT_FALSE(plane.error) << *plane.error;
    EXPECT_EQ(readPackage(plane.file).info.base_shape, BaseShape::Plane);
    EXPECT_EQ(readPackage(plane.file).info.base_params, "{}");
    // The same with a torus in its btf:scene: the base is read from the scene.
    const Edited torus = readEdited(dir, "torus", [](auto& parts) {
        parts[0].spec.erase_attribute("btf:base_shape");
        parts[0].spec.erase_attribute("btf:base_params");
        parts[0].spec.attribute("btf:tiled", 1);
        parts[0].spec.attribute(
            "btf:scene",
            R"({"tiled": true, "base": {"shape": "torus", "params": {"repeat": [4, 2]}}})");
    });
    ASSERT_FALSE(torus.error) << *torus.error;
    const PackageInfo info = readPackage(torus.file).info;
    EXPECT_EQ(info.base_shape, BaseShape::Torus);
    EXPECT_EQ(nlohmann::json::parse(info.base_params),
              nlohmann::json::parse(R"({"repeat": [4, 2]})"));
    // A new package carries the base itself; a bad one is refused naming the attribute.
    const Edited bad = readEdited(
        dir, "bad-shape", [](auto& parts) { parts[0].spec.attribute("btf:base_shape", "cube"); });
    ASSERT_TRUE(bad.error);
    EXPECT_NE(bad.error->find("btf:base_shape"), std::string::npos) << *bad.error;
    const Edited unparsed = readEdited(dir, "bad-params", [](auto& parts) {
        parts[0].spec.attribute("btf:base_shape", "torus");
        parts[0].spec.attribute("btf:tiled", 1);
        parts[0].spec.attribute("btf:base_params", R"({"repeat": [0, 2]})");
    });
    ASSERT_TRUE(unparsed.error);
    EXPECT_NE(unparsed.error->find("base.params.repeat"), std::string::npos) << *unparsed.error;
}

// Each limit a package header carries (core/limits.h), at min - 1, min, max and max + 1: the
// reader refuses exactly the values outside, naming the attribute. An admitted value may
// still be refused for what it contradicts further on (the parts were written for the
// fixture), but not by this limit.
TEST(Package, ReaderChecksTheLimitsTable) {
    const fs::path dir = test::tempDir("package-limits");
    struct Row {
        Limit limit;
        std::string needle;  // what a refusal by this limit names
        std::function<void(std::vector<RawPart>&, int64_t)> edit;
    };
    const std::vector<Row> rows = {
        {kResolution, "btf:resolution",
         [](auto& parts, int64_t v) {
             OIIO::ImageSpec& head = parts[0].spec;
             head.attribute("btf:resolution", int(v));
             std::vector<int> sizes = pyramidLevelSizes(int(v));
             std::string text, levels;
             for (size_t k = 0; k < sizes.size(); ++k) {
                 text += (k ? "," : "") + std::to_string(sizes[k]);
                 levels += std::string(k ? ";" : "") + "6,2,2";
             }
             head.attribute("btf:levels", int(sizes.size()));
             head.attribute("btf:level_sizes", text);
             head.attribute("btf:level_components", levels);
         }},
        {kComponents, "btf:components",
         [](auto& parts, int64_t v) {
             const std::string text = std::to_string(v) + ",2,2";
             parts[0].spec.attribute("btf:components", text);
             parts[0].spec.attribute("btf:requested_components", text);
         }},
        {kImputePasses, "btf:border",
         [](auto& parts, int64_t v) {
             parts[0].spec.attribute("btf:border", "impute-" + std::to_string(v));
         }},
        {kHeightSize, "part 'relief'",
         [](auto& parts, int64_t v) {
             RawPart& relief = part(parts, "relief");
             relief.spec.width = int(v);
             relief.spec.height = 2;
             relief.pixels.assign(size_t(v) * 2 * 4, 0.5f);
         }},
    };
    int n = 0;
    for (const Row& row : rows) {
        const Limit l = row.limit;
        for (const int64_t v : {l.min - 1, l.min, l.max, l.max + 1}) {
            SCOPED_TRACE(std::string(l.key) + " = " + std::to_string(v));
            const Edited e = readEdited(dir, "limit" + std::to_string(n++),
                                        [&](auto& parts) { row.edit(parts, v); });
            if (l.admits(v)) {
                // Refusals by a limit quote its range; other checks do not.
                if (e.error) {
                    EXPECT_EQ(e.error->find(rangeText(l)), std::string::npos) << *e.error;
                }
            } else {
                ASSERT_TRUE(e.error) << "accepted";
                EXPECT_NE(e.error->find(row.needle), std::string::npos) << *e.error;
            }
        }
    }
}

TEST(Package, Version1PackagesReadAsFloatStorage) {
    // A version 1 file is a float package without btf:storage and btf:encoding.
    const Package& p = fixture().package;
    const fs::path dir = test::tempDir("package-v1");
    const fs::path now = dir / "now.btf.exr", old = dir / "v1.btf.exr";
    writePackage(now, p);
    rewrite(now, old, [](std::vector<RawPart>& parts) {
        for (RawPart& part : parts) part.spec.erase_attribute("btf:encoding");
        parts[0].spec.attribute("btf:format_version", 1);
        parts[0].spec.erase_attribute("btf:storage");
    });
    const Package q = readPackage(old);
    EXPECT_EQ(q.info.format_version, 1);
    EXPECT_EQ(q.info.storage, PackageStorage::Float);
    EXPECT_TRUE(sameBits(p.eigen, q.eigen));
    EXPECT_TRUE(sameBits(p.relief, q.relief));
    EXPECT_TRUE(sameBits(p.index_weight, q.index_weight));
    EXPECT_TRUE(sameBits(p.diffuse, q.diffuse));
    // and what this build writes from it is a version 2 float package with the same parts
    const fs::path again = dir / "again.btf.exr";
    writePackage(again, q);
    const Package r = readPackage(again);
    EXPECT_EQ(r.info.format_version, kPackageFormatVersion);
    EXPECT_TRUE(sameBits(p.eigen, r.eigen));
}

TEST(Package, SurfaceReadNeverDecodesTheBtfParts) {
    // An eigen part the full read refuses (a NaN) does not stop the surface read, which
    // therefore never decoded it.
    const fs::path dir = test::tempDir("package-surface-read");
    const fs::path good = dir / "good.btf.exr", bad = dir / "bad.btf.exr";
    writePackage(good, fixture().package);
    rewrite(good, bad, [](std::vector<RawPart>& parts) { part(parts, "eigen").pixels[3] = NAN; });
    expectRefusal(bad, "non-finite");
    const Package s = readPackage(bad, PackageParts::Surface);
    EXPECT_TRUE(s.eigen.empty() && s.weight.empty() && s.index.empty());
    EXPECT_TRUE(sameBits(s.relief, fixture().package.relief));
}
