// The large-buffer helpers (synth/huge_pages.h) are advice only: they must leave a buffer's
// contents as they were (populating pages that already hold data keeps the data) and give
// resizeWithHugePages' caller n zeros, whether the vector was empty or held values before.
#include "synth/huge_pages.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace btf {
namespace {

// A value per index that no zero fill or page reset could produce.
float pattern(size_t i) {
    return float(i % 9973) + 0.5f;
}

TEST(HugePages, PopulatingKeepsTheDataOfAnUnalignedRange) {
    // 70 MiB: more than two of the 32 MiB pieces populateInParallel hands to threads, and a
    // range that starts and ends inside pages.
    const size_t n = (size_t(70) << 20) / sizeof(float);
    std::vector<float> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = pattern(i);
    populateInParallel(v.data() + 3, (n - 7) * sizeof(float));
    size_t wrong = 0;
    for (size_t i = 0; i < n; ++i) wrong += v[i] != pattern(i);
    EXPECT_EQ(wrong, 0u);
}

TEST(HugePages, ResizeGivesZerosOverEarlierValues) {
    const size_t n = (size_t(40) << 20) / sizeof(float);
    std::vector<float> v(n / 2);
    for (size_t i = 0; i < v.size(); ++i) v[i] = pattern(i);
    resizeWithHugePages(v, n);
    ASSERT_EQ(v.size(), n);
    size_t nonzero = 0;
    for (float x : v) nonzero += x != 0.0f;
    EXPECT_EQ(nonzero, 0u);
    // Smaller than the capacity it has now: the same buffer is reused, and still zeroed.
    for (size_t i = 0; i < v.size(); ++i) v[i] = pattern(i);
    resizeWithHugePages(v, n / 4);
    ASSERT_EQ(v.size(), n / 4);
    nonzero = 0;
    for (float x : v) nonzero += x != 0.0f;
    EXPECT_EQ(nonzero, 0u);
}

TEST(HugePages, EmptyAndTinyRangesAreHarmless) {
    std::vector<float> v(16, 1.0f);
    populateInParallel(v.data(), 0);
    populateInParallel(v.data() + 1, 3 * sizeof(float));
    adviseHugePages(v.data(), v.size() * sizeof(float));
    for (float x : v) EXPECT_EQ(x, 1.0f);
    std::vector<float> w;
    resizeWithHugePages(w, 0);
    EXPECT_TRUE(w.empty());
}

}  // namespace
}  // namespace btf
