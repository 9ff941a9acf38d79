// Bonn's DFMF .btf (export/bonn_btf.h, bonn_read.h, bonn_export.h): raw -> .btf -> our own
// reader reconstructs with the factorization's error; the bytes sit where the public readers
// look for them; an exact low-rank BTF comes back exactly, in the readers' pixel order; the
// reader refuses every corruption with one line.
#include "core/directions.h"
#include "core/error.h"
#include "export/bonn_export.h"
#include "export/bonn_read.h"
#include "synth/raw_io.h"
#include "synth/synthetic_btf.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace btf {
namespace {

constexpr int kR = 8;
constexpr int kN = kDirectionCount;

ExportSource sourceOf(const RawBtf& raw, const std::string& name) {
    const auto dir = test::tempDir(name);
    writeRawBtf(dir / "raw.exr", raw);
    return loadExportSource(dir / "raw.exr");
}

const ExportSource& surface() {
    static const ExportSource s = sourceOf(syntheticSurfaceBtf(kR, 0.2f, 11), "surface");
    return s;
}

// Mean squared error of what the file reconstructs against the source, per channel.
std::array<double, 3> readBackMse(const BonnBtf& btf, const ExportSource& source) {
    std::array<double, 3> sums{0.0, 0.0, 0.0};
    for (int v = 0; v < kN; ++v)
        for (int l = 0; l < kN; ++l) {
            const float* rgb = source.btf.image(v, l);
            for (int y = 0; y < kR; ++y)
                for (int x = 0; x < kR; ++x)
                    for (int c = 0; c < 3; ++c) {
                        const double e = double(bonnValue(btf, c, v, l, x, y)) -
                                         double(rgb[(y * kR + x) * 3 + c]);
                        sums[size_t(c)] += e * e;
                    }
        }
    for (double& s : sums) s /= double(kN) * kN * kR * kR;
    return sums;
}

std::string fileBytes(const BonnBtf& btf) {
    return serializeBonnBtf(btf);
}

BonnBtf parse(const std::string& bytes) {
    return parseBonnBtf(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "test.btf");
}

template <typename T>
T at(const std::string& bytes, size_t offset) {
    T v;
    std::memcpy(&v, bytes.data() + offset, sizeof(T));
    return v;
}

TEST(BonnBtf, RawToFileToOurReaderHasTheFactorizationsError) {
    for (int precision : {4, 2}) {
        BonnExportOptions options;
        options.components = 5;
        options.scalar_size = precision;
        const BonnExport result = exportBonn(surface(), options);
        const auto path = test::tempDir("round_trip") / "surface.btf";
        writeBonnBtf(path, result.btf);
        const BonnBtf back = readBonnBtf(path);
        const auto mse = readBackMse(back, surface());
        for (int c = 0; c < 3; ++c) {
            SCOPED_TRACE("precision " + std::to_string(precision) + " channel " +
                         std::to_string(c));
            EXPECT_EQ(back.channels[size_t(c)].components, 5);
            EXPECT_GT(result.mse[size_t(c)], 0.0);  // 5 components do not hold this surface
            // The same float factors, summed in float per value here and by a float GEMM with
            // double squares there: float's rounding of each reconstructed value moves the
            // squared error by about 1e-9 of itself on this surface. 1e-6 still catches one
            // value of the 6561 x 64 off by the residual's rms (2.4e-6 of the sum).
            EXPECT_NEAR(mse[size_t(c)], result.mse[size_t(c)], 1e-6 * result.mse[size_t(c)]);
            // Without rounding, the residual is also energy - captured eigenvalues: Lanczos
            // converges to 1e-9 relative and the float factors add about as much.
            if (precision == 4) {
                EXPECT_NEAR(result.mse_from_eigenvalues[size_t(c)], result.mse[size_t(c)],
                            1e-6 * result.mse[size_t(c)]);
            }
        }
    }
}

TEST(BonnBtf, LowRankBtfComesBackExactlyInTheReadersPixelOrder) {
    // In memory: the raw reader refuses the negative values a random low-rank BTF has.
    ExportSource source;
    source.btf = syntheticLowRankBtf(kR, 3, 5);
    source.directions = surface().directions;
    BonnExportOptions options;
    options.components = 3;
    const BonnBtf btf = parse(fileBytes(exportBonn(source, options).btf));
    float worst = 0.0f, largest = 0.0f;
    for (int v : {0, 9, 40, 80})
        for (int l : {0, 33, 57, 80})
            for (int y = 0; y < kR; ++y)
                for (int x = 0; x < kR; ++x) {
                    // Pixel (x, y) of image (view, light), row 0 on top, as the raw BTF has it.
                    const float want = source.btf.image(v, l)[(y * kR + x) * 3 + 1];
                    worst = std::max(worst, std::abs(bonnValue(btf, 1, v, l, x, y) - want));
                    largest = std::max(largest, std::abs(want));
                }
    // Rank 3 with 3 components: only float rounding of the factors and the 3-term sum.
    EXPECT_LE(worst, 1e-5f * largest);
}

TEST(BonnBtf, EveryDirectionSetGoesThroughTheFile) {
    for (const std::string& name : DirectionSet::knownNames()) {
        SCOPED_TRACE(name);
        const DirectionSet set = DirectionSet::named(name);
        // Rank 2 per channel: a smooth texture times an ABRDF-like function, plus a constant.
        ExportSource source;
        source.btf = RawBtf(kR, set);
        for (const Direction& d : set.directions()) source.directions.push_back({d.theta, d.phi});
        const int n = set.count();
        for (int v = 0; v < n; ++v)
            for (int l = 0; l < n; ++l)
                for (int p = 0; p < kR * kR; ++p)
                    for (int c = 0; c < 3; ++c)
                        source.btf.image(v, l)[p * 3 + c] =
                            0.1f * float(c + 1) + std::cos(0.3f * float(p + c)) *
                                                      std::cos(set.direction(l).theta) *
                                                      (1.0f + 0.5f * std::sin(float(v)));
        BonnExportOptions options;
        options.components = 2;
        const BonnExport result = exportBonn(source, options);
        const BonnBtf btf = parse(fileBytes(result.btf));
        ASSERT_EQ(btf.views.size(), size_t(n));
        ASSERT_EQ(btf.lights.size(), size_t(n));
        for (int i = 0; i < n; ++i) {
            EXPECT_EQ(btf.views[size_t(i)][0], set.direction(i).theta);
            EXPECT_EQ(btf.lights[size_t(i)][1], set.direction(i).phi);
        }
        // Two components hold a rank-2 BTF: what is left is float rounding (values near 1).
        for (int c = 0; c < 3; ++c) EXPECT_LT(result.mse[size_t(c)], 1e-10);
        const float want = source.btf.image(n - 1, n / 2)[(5 * kR + 3) * 3 + 2];
        EXPECT_NEAR(bonnValue(btf, 2, n - 1, n / 2, 3, 5), want, 1e-5f);
    }
}

TEST(BonnBtf, BytesSitWhereThePublicReadersReadThem) {
    BonnExportOptions options;
    options.components = 2;
    const BonnExport result = exportBonn(surface(), options);
    const std::string bytes = fileBytes(result.btf);
    EXPECT_EQ(bytes.substr(0, 10), "!DFMF08FCR");
    // Meta data: Size, Version 4, 3 x 80 text, ppmm, RGB scale, cosine flag, XML length 0,
    // 3 channels named R, G, B: 291 bytes, the count LoadBTF and read_meta_data compare.
    EXPECT_EQ(at<uint32_t>(bytes, 10), 291u);
    EXPECT_EQ(at<uint32_t>(bytes, 14), 4u);
    EXPECT_EQ(at<uint32_t>(bytes, 10 + 272), 3u);
    EXPECT_EQ(bytes.substr(10 + 276, 5), std::string("\1\0\0\0R", 5));
    size_t p = 10 + 291;
    EXPECT_EQ(at<uint32_t>(bytes, p), uint32_t(kN));                            // views
    EXPECT_FLOAT_EQ(at<float>(bytes, p + 4 + 12 + 8 * 7), direction(7).theta);  // light 7 theta
    EXPECT_FLOAT_EQ(at<float>(bytes, p + 4 + 12 + 8 * 7 + 4), direction(7).phi);
    EXPECT_EQ(at<uint32_t>(bytes, p + 4 + 8), uint32_t(kN));  // lights after view 0
    p += 4 + size_t(kN) * (12 + 8 * kN);
    EXPECT_EQ(at<uint32_t>(bytes, p), uint32_t(kR));       // width
    EXPECT_EQ(at<uint32_t>(bytes, p + 8), 0u);             // no rotations
    EXPECT_EQ(at<uint32_t>(bytes, p + 12), 2u);            // components
    EXPECT_EQ(at<int32_t>(bytes, p + 16), 0);              // colour model: plain RGB
    EXPECT_FLOAT_EQ(at<float>(bytes, p + 20 + 12), 1.0f);  // transform (0, 0)
    p += 20 + 12 + 36;
    const size_t k = 2, rows = size_t(kN) * kN, columns = size_t(kR) * kR;
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(uint8_t(bytes[p]), 4u);  // float
        EXPECT_EQ(at<uint32_t>(bytes, p + 1), k);
        EXPECT_EQ(at<uint32_t>(bytes, p + 5), rows);
        EXPECT_EQ(at<uint32_t>(bytes, p + 9), columns);
        // U row (view 3, light 70), component 1, at (3 L + 70) K + 1 after the singular values.
        const size_t u = p + 13 + 4 * k;
        EXPECT_EQ(at<float>(bytes, u + 4 * ((3 * kN + 70) * k + 1)),
                  result.btf.channels[size_t(c)].u[(3 * kN + 70) * k + 1]);
        p = u + 4 * k * (rows + columns);
    }
    EXPECT_EQ(p, bytes.size());  // nothing after: both readers check the file's end
    EXPECT_EQ(fileBytes(parse(bytes)), bytes);
}

TEST(BonnBtf, ReaderRefusesCorruptFilesWithOneLine) {
    BonnExportOptions options;
    options.components = 1;
    const std::string good = fileBytes(exportBonn(surface(), options).btf);
    ASSERT_NO_THROW(parse(good));
    auto refuses = [&](const std::string& bytes, const std::string& what) {
        const std::string message = test::errorOf([&] { parse(bytes); });
        EXPECT_NE(message.find(what), std::string::npos) << "got: " << message;
        EXPECT_EQ(message.rfind("test.btf: ", 0), 0u) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos);
    };
    for (size_t cut : {size_t(0), size_t(5), size_t(10), size_t(100), size_t(301), size_t(5000),
                       good.size() / 2, good.size() - 1})
        refuses(good.substr(0, cut), cut < 9 ? "signature" : "truncated");
    refuses(good + "x", "1 bytes after the last channel");
    std::string bad = good;
    bad[3] = 'X';
    refuses(bad, "signature");
    bad = good;
    bad[10] = char(bad[10] + 1);  // meta-data size off by one
    refuses(bad, "the meta data says 292 bytes");
    bad = good;
    const size_t view1_lights = 10 + 291 + 4 + (12 + 8 * kN) + 8;
    bad[view1_lights] = char(80);  // view 1 with 80 lights
    refuses(bad, "view 1 has 80 lights");
    bad = good;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&bad[bad.size() - 4], &nan, 4);  // the last S x V value
    refuses(bad, "non-finite value in S x V");
    bad = good;
    const size_t width = 10 + 291 + 4 + size_t(kN) * (12 + 8 * kN);
    bad[width] = char(kR + 1);
    refuses(bad, "the sampling says");
    bad = good;
    bad[width + 11] = char(0xff);  // 0xff000000 rotations: more than the file holds
    refuses(bad, "truncated: rotations missing");
    EXPECT_NE(test::errorOf([&] { readBonnBtf(test::tempDir("none") / "missing.btf"); }), "");
}

TEST(BonnBtf, ComponentCountOutOfRangeIsRefused) {
    BonnExportOptions options;
    options.components = 0;
    EXPECT_NE(test::errorOf([&] { exportBonn(surface(), options); }).find("--components 0"),
              std::string::npos);
    options.components = kR * kR + 1;  // more than the 64 pixels of an 8 x 8 BTF
    EXPECT_NE(test::errorOf([&] { exportBonn(surface(), options); }).find("1 to 64"),
              std::string::npos);
}

}  // namespace
}  // namespace btf
