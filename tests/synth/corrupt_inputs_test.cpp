// Hostile files against the readers (README, "Hardening"): every input a fuzzer ever crashed
// on (tests/fuzz/crashers/) and every seed (tests/fuzz/corpus/) replayed through the fuzz
// targets' bodies (the Bonn target's in tests/export/corrupt_bonn_test.cpp, which links the
// export library); then 500 packages (compact version 2, float version 1) and 500 raw BTFs
// (whole and partial; BTF_CORRUPTION_VARIANTS per seed file instead of 250 where set) with
// seeded random byte flips and truncations, each refused with one line or read back valid, none allocating more at once than its file's size can justify
// (core/limits.h fileCanHold) beyond OpenImageIO's fixed conversion buffer.
#include "core/limits.h"
#include "fuzz/fuzz_targets.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>
#include <random>

// The largest single operator new request since the last reset, over every library that
// allocates through it (OpenImageIO, OpenEXR's C++ side, the readers).
namespace {
std::atomic<size_t> g_largest{0};
// The readers read a part's stored rows in bands of about 4 MiB (core/pixel_read.h), rounded
// up to whole 32-row blocks: a constant, not an amount a header can raise. 5 MiB covers the
// rounding for the seeds' rows (a few KiB each). (OpenImageIO's read_image converts through a
// 64 MiB buffer per part whatever its size; the readers do not call it for scanline parts.)
constexpr double kLibraryBuffer = 5.0 * 1024 * 1024;
}  // namespace

// gcc cannot see that these deletes only free what the new above allocated with malloc.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(size_t size) {
    size_t seen = g_largest.load(std::memory_order_relaxed);
    while (size > seen && !g_largest.compare_exchange_weak(seen, size)) {
    }
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
void* operator new[](size_t size) {
    return operator new(size);
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete[](void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, size_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, size_t) noexcept {
    std::free(p);
}

namespace btf {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

Bytes readBytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return Bytes(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const fs::path& file, const Bytes& bytes) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

using Target = void (*)(const uint8_t*, size_t);
const std::vector<std::pair<std::string, Target>> kTargets{{"scene", fuzz::scene},
                                                           {"package", fuzz::package},
                                                           {"raw", fuzz::raw},
                                                           {"raw_part", fuzz::rawPart},
                                                           {"image_name", fuzz::imageName}};

TEST(Crashers, EveryKeptInputAndSeedIsRefusedOrRead) {
    int replayed = 0;
    for (const auto& [name, target] : kTargets) {
        for (const char* folder : {"tests/fuzz/crashers/", "tests/fuzz/corpus/"}) {
            const fs::path dir = test::sourcePath(folder + name);
            if (!fs::is_directory(dir)) continue;
            for (const auto& entry : fs::directory_iterator(dir)) {
                if (!entry.is_regular_file()) continue;
                SCOPED_TRACE(entry.path().string());
                const Bytes input = readBytes(entry.path());
                EXPECT_NO_THROW(target(input.data(), input.size()));
                ++replayed;
            }
        }
    }
    EXPECT_GE(replayed, 5);  // the seeds at least: a moved folder must not pass silently
    fs::remove_all(fuzz::workDir());
}

// One corrupted copy of `valid`: 1 to 16 bytes overwritten (half the time within the first
// 4 KiB, where the headers and offset tables are), a truncation, or both.
Bytes corrupt(const Bytes& valid, std::mt19937_64& rng) {
    Bytes bytes = valid;
    const int kind = int(rng() % 3);
    if (kind != 1) {
        const int flips = 1 + int(rng() % 16);
        for (int k = 0; k < flips; ++k) {
            const size_t span = rng() % 2 ? std::min<size_t>(bytes.size(), 4096) : bytes.size();
            bytes[rng() % span] = uint8_t(rng());
        }
    }
    if (kind != 0) bytes.resize(rng() % bytes.size());
    return bytes;
}

// Corrupted copies per seed file: 250, or BTF_CORRUPTION_VARIANTS (scripts/test.sh's sanitizer
// subset sets fewer, and says why). The seeded sequence is the same, so fewer copies are the
// first ones of the full run.
int variantsPerSeed() {
    const char* set = std::getenv("BTF_CORRUPTION_VARIANTS");
    if (!set || !*set) return 250;
    const int count = std::atoi(set);
    EXPECT_GT(count, 0) << "BTF_CORRUPTION_VARIANTS=" << set;
    return std::max(count, 1);
}

struct Outcome {
    int refused = 0, read = 0;
};

// Runs `read` on `count` corruptions of `seed`: each must throw a one-line btf::Error or
// succeed, with no single allocation above what the corrupted file's size justifies.
Outcome corruptAndRead(const fs::path& seed, const fs::path& file, int count, uint64_t rng_seed,
                       const std::function<void(const fs::path&)>& read) {
    const Bytes valid = readBytes(seed);
    EXPECT_FALSE(valid.empty()) << seed;
    std::mt19937_64 rng(rng_seed);
    Outcome outcome;
    for (int i = 0; i < count && !valid.empty(); ++i) {
        const Bytes bytes = corrupt(valid, rng);
        writeBytes(file, bytes);
        g_largest = 0;
        try {
            read(file);
            ++outcome.read;
        } catch (const Error& e) {
            ++outcome.refused;
            const std::string message = e.what();
            EXPECT_EQ(message.find('\n'), std::string::npos) << "variant " << i << ": " << message;
        }
        const double largest = double(g_largest.load());
        const bool bounded =
            largest <= kLibraryBuffer || fileCanHold(largest, double(bytes.size()));
        if (!bounded) fs::copy_file(file, file.string() + "." + std::to_string(i));  // to look at
        EXPECT_TRUE(bounded) << "variant " << i << " of " << seed << ": " << bytes.size()
                             << " bytes allocated " << largest << " at once";
    }
    return outcome;
}

TEST(Corruption, PackagesAreRefusedInOneLineOrReadValid) {
    const fs::path dir = test::tempDir("packages");
    const int count = variantsPerSeed();
    Outcome total;
    uint64_t rng_seed = 1;
    for (const char* seed : {"compact_v2.btf.exr", "float_v1.btf.exr"}) {
        const Outcome o =
            corruptAndRead(test::sourcePath("tests/fuzz/corpus/package/") / seed, dir / "p.btf.exr",
                           count, rng_seed++, [](const fs::path& f) { readPackage(f); });
        total.refused += o.refused;
        total.read += o.read;
    }
    EXPECT_EQ(total.refused + total.read, 2 * count);
    EXPECT_GT(total.refused, count);  // most corruptions must be noticed, not read as data
}

TEST(Corruption, RawBtfsAreRefusedInOneLineOrReadValid) {
    const fs::path dir = test::tempDir("raw");
    const fs::path corpus = test::sourcePath("tests/fuzz/corpus/");
    const int count = variantsPerSeed();
    const Outcome whole = corruptAndRead(corpus / "raw/raw_r8.exr", dir / "raw.exr", count, 3,
                                         [](const fs::path& f) { readRawBtf(f); });
    const Outcome part = corruptAndRead(corpus / "raw_part/part_0_of_81.exr", dir / "part.exr",
                                        count, 4, [](const fs::path& f) {
                                            RawBtf raw;
                                            readRawPart(f, raw);
                                        });
    EXPECT_EQ(whole.refused + whole.read + part.refused + part.read, 2 * count);
    EXPECT_GT(whole.refused + part.refused, count);
}

// The first part's data window in an EXR file's bytes set to (0, 0) - (side - 1, side - 1):
// the header's box2i attribute "dataWindow" (name, type, size 16, four int32 little-endian).
void claimSide(Bytes& bytes, int32_t side) {
    const std::string key("dataWindow\0box2i\0", 17);
    const auto at = std::search(bytes.begin(), bytes.end(), key.begin(), key.end());
    ASSERT_NE(at, bytes.end());
    uint8_t* box = &*at + key.size() + 4;
    const int32_t values[4] = {0, 0, side - 1, side - 1};
    std::memcpy(box, values, sizeof values);
}

// A header claiming a part far larger than the file: refused before anything is allocated.
TEST(Corruption, AHugeDeclaredPartIsRefusedBeforeAllocating) {
    const fs::path dir = test::tempDir("huge");
    for (const char* seed : {"package/compact_v2.btf.exr", "raw/raw_r8.exr"}) {
        SCOPED_TRACE(seed);
        Bytes bytes = readBytes(test::sourcePath("tests/fuzz/corpus/") / seed);
        claimSide(bytes, 100000);  // 100,000^2 texels: 80 GB of RGBA half, 120 GB of RGB float
        const fs::path file = dir / "huge.exr";
        writeBytes(file, bytes);
        g_largest = 0;
        const std::string message = test::errorOf([&] {
            if (std::string(seed).find("package") == 0)
                readPackage(file);
            else
                readRawBtf(file);
        });
        EXPECT_NE(message, "");
        const double largest = double(g_largest.load());
        EXPECT_TRUE(largest <= kLibraryBuffer || fileCanHold(largest, double(bytes.size())))
            << g_largest.load() << " bytes at once: " << message;
    }
}

}  // namespace
}  // namespace btf
