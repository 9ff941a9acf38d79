// A compact package on the GPU (runtime/textures.h): the formats and bytes the storage asks
// for, the BTF renderer against the package's CPU reconstruction (half eigen and weight
// maps, 8-bit index weights), and relief rendering of the unorm16 relief map with slopes
// derived in the shader against the same package uploaded as float.
#include "core/package.h"
#include "core/package_storage.h"
#include "runtime/gl_context.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "test_package.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

namespace btf {
namespace {

// The test package made compact: the BTF parts rounded to what compact storage keeps, the
// height map to unorm16 and Td to srgb8, as packing a compact scene does.
Package compactPackage() {
    Package p = test::makeTestPackage();
    Image diffuse(p.relief.width, p.relief.height, 4);
    for (size_t t = 0; t < diffuse.texelCount(); ++t)
        for (int c = 0; c < 4; ++c) diffuse.data[t * 4 + c] = 0.2f + 0.6f * float((t + c) % 7) / 7;
    p.diffuse = diffuse;
    compactSurfaceParts(p);
    compactBtfParts(p);
    return p;
}

Image renderRectified(HeadlessRenderer& r, int view, const RenderSettings& s) {
    ViewSpec v;
    v.theta = direction(view).theta;
    v.phi = direction(view).phi;
    v.rectified = true;
    v.width = v.height = r.textures().info().resolution;
    return r.render(makeCamera(r.textures().info(), v), s);
}

TEST(CompactTextures, FormatsAndBytesFollowTheStorage) {
    const Package p = compactPackage();
    HeadlessRenderer r(p);
    std::map<std::string, std::string> formats;
    for (const TextureInfo& t : r.textures().textures()) formats[t.name] = t.format;
    EXPECT_EQ(formats["relief"], "unorm16");
    EXPECT_EQ(formats["eigen"], "half");
    EXPECT_EQ(formats["weight"], "half");
    EXPECT_EQ(formats["diffuse"], "srgb8");
    EXPECT_EQ(formats["index"], "unorm8");
    EXPECT_EQ(formats["index_weight"], "unorm8");
    size_t total = 0;
    for (const auto& [name, bytes] : packagePartBytes(p)) {
        const auto& textures = r.textures().textures();
        const auto it = std::find_if(textures.begin(), textures.end(),
                                     [&](const TextureInfo& t) { return t.name == name; });
        ASSERT_NE(it, textures.end()) << name;
        if (it->levels == 1) {
            EXPECT_EQ(it->bytes, bytes) << name;
        }
        total += bytes;
    }
    EXPECT_GE(r.textures().totalBytes(), total);  // + the diffuse mip chain
}

TEST(CompactTextures, BtfReproducesTheCompactReconstruction) {
    const Package p = compactPackage();
    HeadlessRenderer r(p);
    for (int view : {0, 11, 44, 80})
        for (int light : {0, 40}) {
            RenderSettings s;
            s.mode = RenderMode::Btf;
            s.interpolation = Interpolation::Nearest;
            s.lod = 0.0f;
            s.light = direction(light).vector();
            const Image gl = renderRectified(r, view, s);
            const Image cpu = reconstructImage(p, view, light, 0);
            float worst = 0.0f;
            for (int y = 0; y < gl.height; ++y)
                for (int x = 0; x < gl.width; ++x)
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(worst, std::abs(gl.at(x, y, c) - cpu.at(x, y, c)));
            // the same half values on both sides; float sums in another order (the float
            // package's tolerance in btf_renderer_test)
            EXPECT_LT(worst, 2e-5f) << "view " << view << " light " << light;
        }
}

// Relief rendering of `a` and `b` (the same rectified view and light): largest difference.
double reliefDifference(const Package& a, const Package& b) {
    RenderSettings s;
    s.mode = RenderMode::Relief;
    s.light = glm::normalize(glm::vec3(0.3f, 0.2f, 0.9f));
    Image x, y;
    {
        HeadlessRenderer r(a);
        x = renderRectified(r, 30, s);
    }
    {
        HeadlessRenderer r(b);
        y = renderRectified(r, 30, s);
    }
    double worst = 0.0;
    for (size_t i = 0; i < x.data.size(); ++i)
        worst = std::max(worst, double(std::abs(x.data[i] - y.data[i])));
    return worst;
}

TEST(CompactTextures, ReliefMatchesTheFloatUpload) {
    const Package compact = compactPackage();
    Package as_float = compact;
    as_float.info.storage = PackageStorage::Float;  // relief, eigen, weight uploaded float
    // unorm16 heights converted by the GPU rather than by the CPU's division: float ulps of
    // values below 1, far below 1e-4
    EXPECT_LT(reliefDifference(compact, as_float), 1e-4);
    as_float.info.colour_encoding = {PartEncoding::Float, PartEncoding::Float, PartEncoding::Float};
    // GL specifies sRGB decoding only approximately: llvmpipe's differs from the exact decode
    // (core/package_storage.h srgb8Value) by up to about 4e-4 here, so 1e-3
    EXPECT_LT(reliefDifference(compact, as_float), 1e-3);
}

// Level 0 of texture `t` read back as floats.
std::vector<float> readBack(const TextureInfo& t) {
    static const GLenum kFormat[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
    std::vector<float> texels(size_t(t.width) * size_t(t.height) * size_t(t.channels));
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(t.id, 0, kFormat[t.channels - 1], GL_FLOAT,
                      GLsizei(texels.size() * sizeof(float)), texels.data());
    return texels;
}

// What btf-view uploads (the package read in stored form) is what the values upload.
TEST(CompactTextures, StoredFormUploadsTheSameTexels) {
    const Package compact = compactPackage();
    const auto file = test::tempDir("compact-stored-upload") / "c.btf.exr";
    writePackage(file, compact);
    const Package values = readPackage(file);
    const Package stored = readPackage(file, PackageParts::All, PackageForm::Stored);
    ASSERT_FALSE(stored.stored.empty());
    GlContext context(false);
    const PackageTextures a(values), b(stored);
    ASSERT_EQ(a.textures().size(), b.textures().size());
    EXPECT_EQ(a.minHeight(), b.minHeight());
    EXPECT_EQ(a.maxHeight(), b.maxHeight());
    for (size_t n = 0; n < a.textures().size(); ++n) {
        const TextureInfo& x = a.textures()[n];
        const TextureInfo& y = b.textures()[n];
        SCOPED_TRACE(x.name);
        EXPECT_EQ(x.name, y.name);
        EXPECT_EQ(x.format, y.format);
        EXPECT_EQ(x.width, y.width);
        EXPECT_EQ(x.height, y.height);
        EXPECT_EQ(x.channels, y.channels);
        EXPECT_EQ(x.bytes, y.bytes);
        EXPECT_TRUE(readBack(x) == readBack(y));
    }
}

// Mip level `level` of texture `t` read back as floats.
std::vector<float> readBackLevel(const TextureInfo& t, int level) {
    static const GLenum kFormat[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
    const int w = std::max(t.width >> level, 1), h = std::max(t.height >> level, 1);
    std::vector<float> texels(size_t(w) * size_t(h) * size_t(t.channels));
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(t.id, level, kFormat[t.channels - 1], GL_FLOAT,
                      GLsizei(texels.size() * sizeof(float)), texels.data());
    return texels;
}

const TextureInfo& texture(const PackageTextures& textures, const std::string& name) {
    for (const TextureInfo& t : textures.textures())
        if (t.name == name) return t;
    throw std::runtime_error("no texture " + name);
}

// The srgb8 Td's mip chain (made on the CPU) against the driver's chain of the same values
// uploaded as float (glGenerateMipmap).
TEST(CompactTextures, MipChainFollowsTheDriversBoxFilter) {
    const Package compact = compactPackage();
    ASSERT_EQ(compact.info.colour_encoding[1], PartEncoding::Srgb8);
    Package as_float = compact;
    as_float.info.colour_encoding[1] = PartEncoding::Float;
    GlContext context(false);
    const PackageTextures a(compact), b(as_float);
    const TextureInfo& x = texture(a, "diffuse");
    const TextureInfo& y = texture(b, "diffuse");
    ASSERT_EQ(x.levels, y.levels);
    ASSERT_GT(x.levels, 2);
    for (int level = 1; level < x.levels; ++level) {
        const std::vector<float> p = readBackLevel(x, level), q = readBackLevel(y, level);
        ASSERT_EQ(p.size(), q.size());
        float worst = 0.0f;
        for (size_t i = 0; i < p.size(); ++i) {
            // reading an sRGB texture back gives its codes / 255, undecoded (RGB; A is linear)
            const float linear = i % 4 == 3 ? p[i] : srgb8Value(int(std::lround(p[i] * 255.0f)));
            worst = std::max(worst, std::abs(linear - q[i]));
        }
        // the compact level is rounded to sRGB codes: up to half the largest step in linear
        // (4.5e-3, codes 254 to 255), so 5e-3; a misplaced filter footprint is off by the
        // pattern's steps of 0.09
        EXPECT_LT(worst, 5e-3f) << "level " << level;
    }
}

}  // namespace
}  // namespace btf
