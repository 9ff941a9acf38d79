// Hostile files against the Bonn .btf reader (README, "Hardening"): every input the fuzzer
// ever crashed on (tests/fuzz/crashers/bonn/) and every seed (tests/fuzz/corpus/bonn/)
// replayed through the fuzz target's body, then seeded byte flips and truncations of the
// valid seed, each refused with one line or parsed into matrices of the declared sizes.
#include "fuzz/fuzz_targets.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

namespace btf {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

Bytes readBytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return Bytes(std::istreambuf_iterator<char>(in), {});
}

TEST(BonnCrashers, EveryKeptInputAndSeedIsRefusedOrRead) {
    int replayed = 0;
    for (const char* folder : {"tests/fuzz/crashers/bonn", "tests/fuzz/corpus/bonn"}) {
        const fs::path dir = test::sourcePath(folder);
        if (!fs::is_directory(dir)) continue;
        for (const auto& entry : fs::directory_iterator(dir)) {
            if (!entry.is_regular_file()) continue;
            SCOPED_TRACE(entry.path().string());
            const Bytes input = readBytes(entry.path());
            EXPECT_NO_THROW(fuzz::bonn(input.data(), input.size()));
            ++replayed;
        }
    }
    EXPECT_GE(replayed, 5);  // the seeds at least: a moved folder must not pass silently
}

TEST(BonnCorruption, FlipsAndTruncationsAreRefusedInOneLineOrReadValid) {
    const Bytes valid = readBytes(test::sourcePath("tests/fuzz/corpus/bonn/v4_r.btf"));
    ASSERT_FALSE(valid.empty());
    ASSERT_NO_THROW(parseBonnBtf(valid.data(), valid.size(), "v4_r.btf"));
    std::mt19937_64 rng(17);
    int refused = 0;
    for (int i = 0; i < 2000; ++i) {
        Bytes bytes = valid;
        const int kind = int(rng() % 3);  // flips, a truncation, or both
        if (kind != 1)
            for (int k = 1 + int(rng() % 8); k > 0; --k)
                bytes[rng() % bytes.size()] = uint8_t(rng());
        if (kind != 0) bytes.resize(rng() % bytes.size());
        try {
            fuzz::bonn(bytes.data(), bytes.size());  // checks what parses (sizes, round trip)
            parseBonnBtf(bytes.data(), bytes.size(), "variant.btf");
        } catch (const Error& e) {
            ++refused;
            EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "variant " << i;
        }
    }
    // Every truncation and most flips (a signature, size or count byte) are refused; a flip
    // inside a float that stays finite reads valid, so not all are.
    EXPECT_GT(refused, 1000);
    EXPECT_LT(refused, 2000);
}

}  // namespace
}  // namespace btf
