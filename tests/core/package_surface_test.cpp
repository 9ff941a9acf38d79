// btf:surface (README, "Package file"): "none" is written only for a package without a
// surface, absent reads as a surface, any other value is refused; the render mode such a
// package gets (core/package_surface.h surfaceRenderMode).
#include "core/package_surface.h"
#include "core/error.h"
#include "core/package.h"
#include "gl/test_package.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <fstream>

namespace btf {
namespace {

namespace fs = std::filesystem;

TEST(PackageSurface, AttributeIsWrittenOnlyWithoutASurface) {
    const fs::path dir = test::tempDir("package_surface");
    const fs::path with = dir / "with.btf.exr", without = dir / "without.btf.exr";
    Package p = test::makeTestPackage();
    writePackage(with, p);
    p.info.surface = false;
    writePackage(without, p);
    // Packages with a surface carry no attribute, so their bytes are those of before.
    EXPECT_EQ(test::readFile(with).find("btf:surface"), std::string::npos);
    EXPECT_TRUE(readPackage(with).info.surface);
    EXPECT_FALSE(readPackage(without).info.surface);
    EXPECT_FALSE(readPackage(without, PackageParts::Surface).info.surface);

    // Another value in place of "none" (same length: the header stays well-formed).
    std::string bytes = test::readFile(without);
    const size_t name = bytes.find("btf:surface");
    ASSERT_NE(name, std::string::npos);
    const size_t value = bytes.find("none", name);
    ASSERT_NE(value, std::string::npos);
    bytes.replace(value, 4, "flat");
    const fs::path odd = dir / "odd.btf.exr";
    std::ofstream(odd, std::ios::binary) << bytes;
    try {
        readPackage(odd);
        ADD_FAILURE() << "btf:surface = flat was read";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("btf:surface is \"flat\""), std::string::npos)
            << e.what();
    }
}

TEST(PackageSurface, WithoutASurfaceMixedFallsBackAndReliefIsRefused) {
    PackageInfo info;
    for (RenderMode m : {RenderMode::Relief, RenderMode::Btf, RenderMode::Mixed})
        EXPECT_EQ(surfaceRenderMode(info, m), m);
    EXPECT_EQ(reliefUnavailable(info), "");
    info.surface = false;
    EXPECT_EQ(surfaceRenderMode(info, RenderMode::Btf), RenderMode::Btf);
    EXPECT_EQ(surfaceRenderMode(info, RenderMode::Mixed), RenderMode::Btf);
    EXPECT_THROW(surfaceRenderMode(info, RenderMode::Relief), Error);
    EXPECT_NE(reliefUnavailable(info).find("no surface"), std::string::npos);
}

}  // namespace
}  // namespace btf
