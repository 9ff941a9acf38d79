// A compact package on the GPU (runtime/textures.h): the formats and bytes the storage asks
// for, the BTF renderer against the package's CPU reconstruction (half eigen and weight
// maps, 8-bit index weights), and relief rendering of the unorm16 relief map with slopes
// derived in the shader against the same package uploaded as float.
#include "core/package.h"
#include "core/package_storage.h"
#include "runtime/headless.h"
#include "runtime/textures.h"
#include "test_package.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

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

}  // namespace
}  // namespace btf
