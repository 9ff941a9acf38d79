#include "core/degrees.h"

#include <gtest/gtest.h>

namespace btf {
namespace {

TEST(Degrees, ParsesExactlyTwoNumbers) {
    const auto a = parseDegreePair("30,45");
    ASSERT_TRUE(a);
    EXPECT_EQ(a->first, 30.0f);
    EXPECT_EQ(a->second, 45.0f);
    const auto b = parseDegreePair("0.5,-720");
    ASSERT_TRUE(b);
    EXPECT_EQ(b->second, -720.0f);
    for (const char* bad :
         {"", "30", "30,", ",45", "30;45", "30,45,0", "30x,45", "30,45y", "a,b", "1e99,0"})
        EXPECT_FALSE(parseDegreePair(bad)) << bad;
}

TEST(Degrees, WrapsIntoOneTurn) {
    EXPECT_EQ(wrapDegrees360(0.0f), 0.0f);
    EXPECT_EQ(wrapDegrees360(360.0f), 0.0f);
    EXPECT_EQ(wrapDegrees360(-90.0f), 270.0f);
    EXPECT_EQ(wrapDegrees360(725.0f), 5.0f);
    // fmod of a tiny negative rounds back up to 360 when 360 is added: must land on 0
    EXPECT_LT(wrapDegrees360(-1e-6f), 360.0f);
    EXPECT_GE(wrapDegrees360(-1e-6f), 0.0f);
}

}  // namespace
}  // namespace btf
