// The name tables (core/names.h): every enumerator has exactly one name, names parse back to
// their value, and impute-N carries its count.
#include "core/names.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace btf {
namespace {

// Every table entry round-trips, names are unique, and the table lists the enum's values
// 0 .. n - 1 in order, so no enumerator is missing (each enum here counts from 0).
template <typename E>
void expectCompleteTable() {
    std::set<std::string> seen;
    int expected = 0;
    for (const auto& entry : Names<E>::table) {
        EXPECT_EQ(int(entry.value), expected++) << entry.name;
        EXPECT_TRUE(seen.insert(entry.name).second) << entry.name << " twice";
        EXPECT_STREQ(toString(entry.value), entry.name);
        EXPECT_EQ(parseName<E>(entry.name), entry.value) << entry.name;
    }
    EXPECT_EQ(parseName<E>(""), std::nullopt);
    EXPECT_EQ(parseName<E>("no-such-name"), std::nullopt);
    EXPECT_STREQ(toString(E(expected)), "?");  // one past the last enumerator
}

TEST(Names, EveryTableIsComplete) {
    expectCompleteTable<DiffuseModel>();
    expectCompleteTable<SpecularModel>();
    expectCompleteTable<BorderMode>();
    expectCompleteTable<MeanMode>();
    expectCompleteTable<PackageStorage>();
    expectCompleteTable<BaseShape>();
    expectCompleteTable<RenderMode>();
    expectCompleteTable<Interpolation>();
    expectCompleteTable<WeightFilter>();
    expectCompleteTable<TextureFilter>();
}

TEST(Names, ListsReadAsMessages) {
    EXPECT_EQ(nameList<RenderMode>(" or "), "relief, btf or mixed");
    EXPECT_EQ(nameList<DiffuseModel>(), "none, lambert, oren-nayar");
    // The scene and package readers' border messages quote these exactly.
    EXPECT_EQ(borderNameList(), "none, black, average, impute-N");
    EXPECT_EQ(borderNameList(" or "), "none, black, average or impute-N");
}

TEST(Names, BorderCarriesTheImputeCount) {
    using P = std::pair<BorderMode, int>;
    EXPECT_EQ(parseBorder("none"), P(BorderMode::None, 0));
    EXPECT_EQ(parseBorder("average"), P(BorderMode::Average, 0));
    EXPECT_EQ(parseBorder("impute-7"), P(BorderMode::Impute, 7));
    EXPECT_EQ(parseBorder("impute-007"), P(BorderMode::Impute, 7));
    EXPECT_EQ(parseBorder("impute-0"), P(BorderMode::Impute, 0));  // its range is the caller's
    EXPECT_EQ(parseBorder("impute"), std::nullopt);
    EXPECT_EQ(parseBorder("impute-"), std::nullopt);
    EXPECT_EQ(parseBorder("impute-1x"), std::nullopt);
    EXPECT_EQ(parseBorder("impute-1234567890"), std::nullopt);  // 10 digits may overflow
    EXPECT_EQ(parseBorder("Average"), std::nullopt);
    EXPECT_EQ(borderName(BorderMode::Impute, 12), "impute-12");
    EXPECT_EQ(borderName(BorderMode::Black, 0), "black");
}

}  // namespace
}  // namespace btf
