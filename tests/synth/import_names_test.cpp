// The image-set file names (synth/import_names.h): both namings, and what is refused.
#include "synth/import_names.h"

#include <gtest/gtest.h>

namespace btf {
namespace {

TEST(ImportNames, ReadsUbo2003Names) {
    const auto n = parseImageSetName("tl015 pl060 tv030 pv120.jpg");
    ASSERT_TRUE(n);
    EXPECT_EQ(n->naming, ImageSetNaming::Ubo2003);
    EXPECT_EQ(n->light_theta, 15);
    EXPECT_EQ(n->light_phi, 60);
    EXPECT_EQ(n->view_theta, 30);
    EXPECT_EQ(n->view_phi, 120);
    EXPECT_EQ(n->extension, "jpg");
    EXPECT_TRUE(parseImageSetName("tl000 pl000 tv075 pv345.JPEG"));
}

TEST(ImportNames, ReadsUtiaNames) {
    const auto n = parseImageSetName("tl075_pl345_tv000_pv000.png");
    ASSERT_TRUE(n);
    EXPECT_EQ(n->naming, ImageSetNaming::Utia);
    EXPECT_EQ(n->light_theta, 75);
    EXPECT_EQ(n->light_phi, 345);
    EXPECT_EQ(n->view_theta, 0);
    EXPECT_EQ(n->view_phi, 0);
    EXPECT_EQ(n->extension, "png");
    EXPECT_TRUE(parseImageSetName("tl015_pl000_tv030_pv120.exr"));
}

TEST(ImportNames, RefusesEverythingElse) {
    for (const char* bad : {"", "t", "tl015", "tl015 pl060 tv030 pv120", "tl015 pl060 tv030 pv120.",
                            "tl015 pl060 tv030 pv120.png",   // UBO2003 is JPEG
                            "tl015_pl060_tv030_pv120.jpg",   // UTIA is PNG / EXR
                            "tl015 pl060_tv030 pv120.jpg",   // mixed separators
                            "tl15 pl060 tv030 pv120.jpg",    // two digits
                            "tl0150 pl060 tv030 pv120.jpg",  // four digits
                            "tl091 pl060 tv030 pv120.jpg",   // theta beyond 90
                            "tl015 pl360 tv030 pv120.jpg",   // phi 360
                            "tl-15 pl060 tv030 pv120.jpg", "xl015 pl060 tv030 pv120.jpg",
                            "tl015 pl060 tv030 pv120.jpg.bak", "tl015  pl060 tv030 pv120.jpg"}) {
        EXPECT_FALSE(parseImageSetName(bad)) << bad;
    }
}

}  // namespace
}  // namespace btf
