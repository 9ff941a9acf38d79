// Compact package storage (core/package_storage.h, README "Package file"): the encodings'
// round trips, a bit-exact file round trip, the reconstruction error against the float
// package's, highlights beyond half range, a constant-zero channel, a 1-component package,
// version 1 files, the surface-only read and each direction set's own index codes.
#include "core/directions.h"
#include "core/error.h"
#include "core/log.h"
#include "core/package.h"
#include "core/package_storage.h"
#include "core/relief_map.h"
#include "synth/compress.h"
#include "synth/pack.h"
#include "synth/synthetic_btf.h"
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <vector>

using namespace btf;
namespace fs = std::filesystem;

namespace {

Scene makeScene(int size, PackageStorage storage, std::array<int, 3> components = {6, 2, 2}) {
    Scene s;
    s.name = "compact-test";
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    s.height = Image(size, size, 1);
    for (float& h : s.height.data) h = unit(rng);
    s.depth = 0.1f;
    s.ambient.image = Image(1, 1, 3, 0.02f);
    s.diffuse.image = Image(size, size, 4);
    for (float& v : s.diffuse.image.data) v = 0.05f + 0.9f * unit(rng);  // LDR, none near 0: srgb8
    s.specular.image = Image(size, size, 4);
    for (float& v : s.specular.image.data) v = 4.0f * unit(rng);  // > 1: half
    s.diffuse_model = DiffuseModel::OrenNayar;
    s.specular_model = SpecularModel::BlinnPhong;
    s.btf.resolution = 16;
    s.btf.components = components;
    s.btf.storage = storage;
    s.json = {{"version", 1}, {"name", s.name}};
    if (storage == PackageStorage::Compact) quantizeForStorage(s);
    return s;
}

bool sameBits(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && a.channels == b.channels &&
           a.data.size() == b.data.size() &&
           std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0;
}

void expectSameParts(const Package& p, const Package& q) {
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
    EXPECT_EQ(p.info.storage, q.info.storage);
    EXPECT_EQ(p.info.colour_encoding, q.info.colour_encoding);
}

Package packScene(const Scene& scene, const RawBtf& raw) {
    return packBtf(compressBtf(raw, scene.btf), scene);
}

}  // namespace

TEST(PackageStorage, EncodingsRoundTrip) {
    for (int k = 0; k < 256; ++k) {
        EXPECT_EQ(srgb8Code(srgb8Value(k)), k);
        EXPECT_EQ(unorm8Code(unorm8Value(k)), k);
    }
    for (int k = 0; k < 65536; k += 7) EXPECT_EQ(unorm16Code(unorm16Value(uint16_t(k))), k);
    // sRGB decode is increasing, so the nearest code is well defined
    for (int k = 1; k < 256; ++k) EXPECT_LT(srgb8Value(k - 1), srgb8Value(k));
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int n = 0; n < 10000; ++n) {
        const float v = unit(rng);
        // the floor code never rounds up: a cone ratio may only shrink
        EXPECT_LE(unorm16Value(unorm16FloorCode(v)), v);
        EXPECT_GT(unorm16Value(uint16_t(unorm16FloorCode(v) + 1)), v);
        // nearest sRGB code: no other code is closer
        const int c = srgb8Code(v);
        for (int d : {-1, 1})
            if (c + d >= 0 && c + d <= 255) {
                EXPECT_LE(std::abs(srgb8Value(c) - v), std::abs(srgb8Value(c + d) - v));
            }
    }
}

TEST(PackageStorage, ColourMapsChooseTheirEncodingByValue) {
    Image eight(4, 4, 4);
    for (size_t i = 0; i < eight.data.size(); ++i) eight.data[i] = float(i % 256) * (1.0f / 255);
    EXPECT_EQ(colourMapEncoding(eight), PartEncoding::Unorm8);
    Image ldr(4, 4, 3, 0.3f);
    EXPECT_EQ(colourMapEncoding(ldr), PartEncoding::Srgb8);
    ldr.data[5] = 1e-6f;  // sRGB would make it 0: a Cook-Torrance m must stay > 0
    EXPECT_EQ(colourMapEncoding(ldr), PartEncoding::Half);
    Image hdr(4, 4, 4, 0.5f);
    hdr.data[3] = 100.0f;  // a shininess
    EXPECT_EQ(colourMapEncoding(hdr), PartEncoding::Half);
    hdr.data[2] = 1e5f;  // beyond half range
    EXPECT_EQ(colourMapEncoding(hdr), PartEncoding::Float);
    EXPECT_EQ(colourMapEncoding(Image(1, 1, 3, 0.123f)), PartEncoding::Float);
    // quantizing keeps the choice: a value just above 1 stays above 1
    Image edge(4, 4, 3, 0.5f);
    edge.data[0] = 1.0001f;
    quantizeImage(edge, PartEncoding::Half);
    EXPECT_GT(edge.data[0], 1.0f);
    EXPECT_EQ(colourMapEncoding(edge), PartEncoding::Half);
    // A map of many parallel chunks: one value in the last chunk decides as it does alone.
    Image big(256, 256, 4);
    for (size_t i = 0; i < big.data.size(); ++i) big.data[i] = float(i % 256) * (1.0f / 255);
    EXPECT_EQ(colourMapEncoding(big), PartEncoding::Unorm8);
    big.data[big.data.size() - 2] = 0.3f;  // in [0, 1], off the 8-bit codes
    EXPECT_EQ(colourMapEncoding(big), PartEncoding::Srgb8);
    big.data[big.data.size() - 3] = 2.0f;
    EXPECT_EQ(colourMapEncoding(big), PartEncoding::Half);
    big.data[big.data.size() - 4] = 1e5f;
    EXPECT_EQ(colourMapEncoding(big), PartEncoding::Float);
}

TEST(PackageStorage, CompactRoundTripIsBitExact) {
    setLogLevel(LogLevel::Quiet);
    const Scene scene = makeScene(20, PackageStorage::Compact);
    const Package p = packScene(scene, syntheticSurfaceBtf(16, 0.1f, 3));
    EXPECT_EQ(p.info.storage, PackageStorage::Compact);
    EXPECT_EQ(p.info.colour_encoding[0], PartEncoding::Float);  // 1 x 1
    EXPECT_EQ(p.info.colour_encoding[1], PartEncoding::Srgb8);
    EXPECT_EQ(p.info.colour_encoding[2], PartEncoding::Half);
    const fs::path file = test::tempDir("package-compact") / "compact.btf.exr";
    writePackage(file, p);
    const Package q = readPackage(file);
    EXPECT_EQ(q.info.format_version, kPackageFormatVersion);
    expectSameParts(p, q);
    // the surface the synthesizer traced is the one stored: heights unchanged by packing
    const ReliefMap traced = buildReliefMap(scene.height, scene.depth, scene.tiled);
    for (size_t t = 0; t < traced.texels.texelCount(); ++t) {
        ASSERT_EQ(q.relief.data[t * 4 + kReliefHeight], traced.texels.data[t * 4 + kReliefHeight]);
        ASSERT_EQ(q.relief.data[t * 4 + kReliefSlopeU], traced.texels.data[t * 4 + kReliefSlopeU]);
        ASSERT_EQ(q.relief.data[t * 4 + kReliefSlopeV], traced.texels.data[t * 4 + kReliefSlopeV]);
        // cone ratios rounded down only, by less than one unorm16 step
        const float cone = q.relief.data[t * 4 + kReliefCone];
        ASSERT_LE(cone, traced.texels.data[t * 4 + kReliefCone]);
        ASSERT_GT(cone + 1.0f / 65535.0f, traced.texels.data[t * 4 + kReliefCone]);
    }
    // the index map weights are 8-bit and sum to 1 exactly in codes
    for (size_t t = 0; t < q.index_weight.texelCount(); ++t) {
        int sum = 0;
        for (int c = 0; c < 3; ++c) sum += unorm8Code(q.index_weight.data[t * 3 + c]);
        ASSERT_EQ(sum, 255);
    }
}

TEST(PackageStorage, ErrorWithinOnePercentOfTheFloatPackage) {
    setLogLevel(LogLevel::Quiet);
    const RawBtf raw = syntheticSurfaceBtf(16, 0.1f, 3);
    for (const std::array<int, 3> components : {std::array<int, 3>{6, 2, 2}, {1, 0, 0}}) {
        SCOPED_TRACE(components[0]);
        // the same BTF, compressed once, stored both ways
        Scene scene = makeScene(20, PackageStorage::Float, components);
        const CompressedBtf btf = compressBtf(raw, scene.btf);
        const double float_mse = packageRgbMse(packBtf(btf, scene), raw);
        scene.btf.storage = PackageStorage::Compact;
        const Package compact = packBtf(btf, scene);
        const fs::path file = test::tempDir("package-compact-error") / "c.btf.exr";
        writePackage(file, compact);
        const double compact_mse = packageRgbMse(readPackage(file), raw);
        ASSERT_GT(float_mse, 0.0);
        // the bound: half factors add rounding far below the truncation error
        EXPECT_LT(std::abs(compact_mse / float_mse - 1.0), 0.01)
            << float_mse << " vs " << compact_mse;
    }
}

TEST(PackageStorage, HighlightsBeyondHalfRangeSurvive) {
    setLogLevel(LogLevel::Quiet);
    RawBtf raw = syntheticSurfaceBtf(16, 0.1f, 3);
    float peak = 0.0f;
    for (float& v : raw.rgb) peak = std::max(peak, v *= 1e6f);
    ASSERT_GT(peak, 1e5f);  // well beyond half's 65504
    Scene scene = makeScene(20, PackageStorage::Float);
    const CompressedBtf btf = compressBtf(raw, scene.btf);
    const Package reference = packBtf(btf, scene);
    scene.btf.storage = PackageStorage::Compact;
    const fs::path file = test::tempDir("package-compact-hdr") / "hdr.btf.exr";
    writePackage(file, packBtf(btf, scene));
    const Package q = readPackage(file);
    for (const Image* image : {&q.eigen, &q.weight})
        for (float v : image->data) ASSERT_TRUE(std::isfinite(v) && std::abs(v) <= kHalfMax);
    for (int view : {0, 40, 80}) {
        const Image a = reconstructImage(reference, view, 7);
        const Image b = reconstructImage(q, view, 7);
        double err = 0.0, power = 0.0;
        for (size_t i = 0; i < a.data.size(); ++i) {
            err += double(a.data[i] - b.data[i]) * (a.data[i] - b.data[i]);
            power += double(a.data[i]) * a.data[i];
        }
        // half keeps 11 significant bits: relative rounding 2^-11 per factor, far below 1e-3
        EXPECT_LT(std::sqrt(err / power), 1e-3) << view;
    }
}

TEST(PackageStorage, ConstantZeroChannelStaysZero) {
    setLogLevel(LogLevel::Quiet);
    const RawBtf grey = syntheticSurfaceBtf(16, 0.1f, 3, true);  // Cb = Cr = 0 exactly
    Scene scene = makeScene(20, PackageStorage::Compact);
    const Package p = packScene(scene, grey);
    const fs::path file = test::tempDir("package-compact-grey") / "grey.btf.exr";
    writePackage(file, p);
    const Package q = readPackage(file);
    expectSameParts(p, q);
    for (int view : {0, 50}) {
        const Image image = reconstructImage(q, view, 30);
        for (size_t t = 0; t < image.texelCount(); ++t) {
            // grey in, grey out: R = G = B up to the YCbCr round trip's float rounding
            ASSERT_NEAR(image.data[t * 3], image.data[t * 3 + 1], 1e-5f);
            ASSERT_NEAR(image.data[t * 3], image.data[t * 3 + 2], 1e-5f);
        }
    }
}

TEST(PackageStorage, WriterRefusesValuesTheStorageCannotKeep) {
    setLogLevel(LogLevel::Quiet);
    Package p = packScene(makeScene(20, PackageStorage::Compact), syntheticSurfaceBtf(16, 0.1f, 3));
    p.eigen.data[5] = 0.1f;  // not a half
    // A later one, chunks of the parallel encoding away: the error names the first.
    ASSERT_GT(p.eigen.data.size(), size_t(1) << 17);
    p.eigen.data[p.eigen.data.size() - 5] = 0.3f;
    const fs::path file = test::tempDir("package-compact-refuse") / "bad.btf.exr";
    try {
        writePackage(file, p);
        ADD_FAILURE() << "a non-half eigen value was written";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("part 'eigen'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("holds 0.100000"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(file));
}

TEST(PackageStorage, IndexCodesAreEachSetsOwn) {
    std::vector<const StoredTexels*> first;
    for (const DirectionSet* set :
         {&DirectionSet::thesis(), &DirectionSet::ubo2003(), &DirectionSet::ubo2014()}) {
        SCOPED_TRACE(set->name());
        const StoredTexels& codes = compactIndexCodes(*set);
        const StoredTexels& weights = compactIndexWeightCodes(*set);
        EXPECT_EQ(&codes, &compactIndexCodes(DirectionSet::named(set->name())));  // cached
        const Image full = set->buildIndexMap(kIndexMapWidth, kIndexMapHeight);
        ASSERT_EQ(codes.width, full.width);
        ASSERT_EQ(codes.height, full.height);
        int top = 0;
        for (size_t t = 0; t < full.texelCount(); ++t) {
            int sum = 0;
            for (int c = 0; c < 3; ++c) {
                const int code = codes.data[t * 3 + size_t(c)];
                ASSERT_EQ(float(code), full.data[t * 6 + size_t(c)]) << "texel " << t;
                top = std::max(top, code);
                sum += weights.data[t * 3 + size_t(c)];
            }
            ASSERT_EQ(sum, 255) << "texel " << t;
        }
        EXPECT_EQ(top, set->count() - 1);  // every direction, 150 for ubo2014-151
        first.push_back(&codes);
    }
    // three sets, three tables (ubo2003-81 has the default's count but other thetas)
    const auto differ = [](const StoredTexels& a, const StoredTexels& b) {
        return std::memcmp(a.data.get(), b.data.get(), a.bytes()) != 0;
    };
    EXPECT_TRUE(differ(*first[0], *first[1]));
    EXPECT_TRUE(differ(*first[0], *first[2]));
}

TEST(PackageStorage, SurfaceReadSkipsTheBtfParts) {
    setLogLevel(LogLevel::Quiet);
    const Package p =
        packScene(makeScene(20, PackageStorage::Compact), syntheticSurfaceBtf(16, 0.1f, 3));
    const fs::path file = test::tempDir("package-compact-surface") / "s.btf.exr";
    writePackage(file, p);
    const Package s = readPackage(file, PackageParts::Surface);
    EXPECT_TRUE(s.eigen.empty() && s.weight.empty() && s.mean.empty() && s.index.empty());
    EXPECT_TRUE(sameBits(s.relief, p.relief));
    EXPECT_TRUE(sameBits(s.diffuse, p.diffuse));
    EXPECT_TRUE(sameBits(s.specular, p.specular));
}

namespace {

// A compact package with every stored encoding: half eigen, weight and Ts, srgb8 Td, unorm16
// relief, a float 1 x 1 Ta.
fs::path writeCompact(const std::string& dir, Package* package = nullptr) {
    setLogLevel(LogLevel::Quiet);
    const Package p =
        packScene(makeScene(20, PackageStorage::Compact), syntheticSurfaceBtf(16, 0.1f, 3));
    const fs::path file = test::tempDir(dir) / "compact.btf.exr";
    writePackage(file, p);
    if (package) *package = p;
    return file;
}

// Every stored value of `texels` against channels 0..channels-1 of `values`' texels.
void expectStoredValues(const StoredTexels& texels, const Image& values, int value_offset = 0) {
    ASSERT_EQ(texels.width, values.width);
    ASSERT_EQ(texels.height, values.height);
    const size_t count = values.texelCount() * size_t(texels.channels);
    for (size_t i = 0; i < count; ++i) {
        const size_t t = i / size_t(texels.channels), c = i % size_t(texels.channels);
        ASSERT_EQ(storedValue(texels, i),
                  values.data[t * size_t(values.channels) + size_t(value_offset) + c])
            << "value " << i;
    }
}

// Rewrites `from` part by part through OpenImageIO as floats (each part keeps its pixel
// type), `edit` changing the named part's values first.
void rewritePart(const fs::path& from, const fs::path& to, const std::string& name,
                 const std::function<void(std::vector<float>&)>& edit) {
    auto in = OIIO::ImageInput::open(from.string());
    ASSERT_TRUE(in);
    std::vector<OIIO::ImageSpec> specs;
    std::vector<std::vector<float>> pixels;
    for (int s = 0; in->seek_subimage(s, 0); ++s) {
        specs.push_back(in->spec());
        pixels.emplace_back(size_t(in->spec().width) * in->spec().height * in->spec().nchannels);
        ASSERT_TRUE(in->read_image(s, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT,
                                   pixels.back().data()));
        if (in->spec().get_string_attribute("oiio:subimagename") == name) edit(pixels.back());
    }
    in.reset();
    auto out = OIIO::ImageOutput::create(to.string());
    ASSERT_TRUE(out->open(to.string(), int(specs.size()), specs.data())) << out->geterror();
    for (size_t i = 0; i < specs.size(); ++i) {
        if (i > 0) {
            ASSERT_TRUE(out->open(to.string(), specs[i], OIIO::ImageOutput::AppendSubimage));
        }
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels[i].data()));
    }
    ASSERT_TRUE(out->close());
}

std::string refusal(const fs::path& file, PackageForm form) {
    try {
        readPackage(file, PackageParts::All, form);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(PackageStorage, StoredFormHoldsTheValuesItStores) {
    Package p;
    const fs::path file = writeCompact("package-stored-form", &p);
    const Package values = readPackage(file);
    const Package stored = readPackage(file, PackageParts::All, PackageForm::Stored);
    EXPECT_TRUE(stored.eigen.empty() && stored.weight.empty() && stored.relief.empty() &&
                stored.diffuse.empty() && stored.specular.empty() && stored.index.empty() &&
                stored.index_weight.empty());
    for (const char* name :
         {"eigen", "weight", "relief", "diffuse", "specular", "index", "index_weight"})
        EXPECT_EQ(stored.stored.count(name), 1u) << name;
    expectStoredValues(stored.stored.at("eigen"), values.eigen);
    expectStoredValues(stored.stored.at("weight"), values.weight);
    expectStoredValues(stored.stored.at("diffuse"), values.diffuse);
    expectStoredValues(stored.stored.at("specular"), values.specular);
    expectStoredValues(stored.stored.at("index_weight"), values.index_weight);
    // relief: height and cone ratio (channels 0 and 1 of the 4 the values hold)
    ASSERT_EQ(kReliefCone, kReliefHeight + 1);
    expectStoredValues(stored.stored.at("relief"), values.relief, kReliefHeight);
    const StoredTexels& index = stored.stored.at("index");
    for (size_t i = 0; i < values.index.data.size(); ++i)
        ASSERT_EQ(float(index.data[i]), values.index.data[i]) << "index value " << i;
    // the float parts are the values
    EXPECT_TRUE(sameBits(stored.ambient, values.ambient));
    EXPECT_TRUE(sameBits(stored.mean, values.mean));
    EXPECT_TRUE(sameBits(stored.projection, values.projection));
    EXPECT_EQ(stored.info.colour_encoding, values.info.colour_encoding);
    // the surface read in stored form: the same relief texels, no BTF part
    const Package surface = readPackage(file, PackageParts::Surface, PackageForm::Stored);
    EXPECT_EQ(surface.stored.count("eigen"), 0u);
    EXPECT_TRUE(surface.mean.empty());
    expectStoredValues(surface.stored.at("relief"), values.relief, kReliefHeight);
}

TEST(PackageStorage, StoredFormRefusesWhatTheValuesReadRefuses) {
    const fs::path good = writeCompact("package-stored-refusals");
    const fs::path bad = good.parent_path() / "bad.btf.exr";
    const struct {
        const char* part;
        std::function<void(std::vector<float>&)> edit;
        const char* needle;
    } cases[] = {
        {"eigen", [](std::vector<float>& v) { v[5] = NAN; }, "non-finite"},
        {"weight", [](std::vector<float>& v) { v[2] = INFINITY; }, "non-finite"},
        {"diffuse", [](std::vector<float>& v) { v[1] = 0.5f; }, "not an srgb8 code"},
        {"diffuse", [](std::vector<float>& v) { v[1] = 256.0f; }, "not an srgb8 code"},
        {"relief", [](std::vector<float>& v) { v[0] = 70000.0f; }, "outside unorm16"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(std::string(c.part) + " " + c.needle);
        rewritePart(good, bad, c.part, c.edit);
        for (PackageForm form : {PackageForm::Values, PackageForm::Stored}) {
            const std::string message = refusal(bad, form);
            EXPECT_NE(message.find("part '" + std::string(c.part) + "'"), std::string::npos)
                << message;
            EXPECT_NE(message.find(c.needle), std::string::npos) << message;
        }
    }
}
