// The OpenEXR header walk (core/exr_header_check.h) against attributes whose size field
// disagrees with their value: OpenEXR reads a type it knows by its own encoding, so a wrong
// size moves every later attribute onto other bytes, where a garbage size can ask for
// gigabytes (a fuzzed package of 10 KB asked for 1.8 GB). Refused before OpenEXR reads.
#include "core/error.h"
#include "core/exr_header_check.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

namespace {

namespace fs = std::filesystem;
using namespace btf;

void writeAll(const fs::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), std::streamsize(bytes.size()));
}

// Adds `delta` to the size field of the first attribute named `key` (name, type, int32).
void growSize(std::string& bytes, const std::string& key, int32_t delta) {
    const size_t at = bytes.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    int32_t size;
    std::memcpy(&size, &bytes[at + key.size()], 4);
    size += delta;
    std::memcpy(&bytes[at + key.size()], &size, 4);
}

const fs::path kSeed = "tests/fuzz/corpus/package/compact_v2.btf.exr";

TEST(ExrAttributeSize, TheSeedPasses) {
    EXPECT_NO_THROW(checkExrHeaders(test::sourcePath(kSeed.string()), "seed"));
}

TEST(ExrAttributeSize, ASizeThatDisagreesWithItsTypeIsRefused) {
    const fs::path dir = test::tempDir("exr_attribute_size");
    const std::string seed = test::readFile(test::sourcePath(kSeed.string()));
    // A channel list, a fixed-size box and int, each claiming more or fewer bytes than it holds.
    const std::pair<std::string, int32_t> cases[] = {{std::string("channels\0chlist\0", 16), 18},
                                                     {std::string("channels\0chlist\0", 16), -1},
                                                     {std::string("dataWindow\0box2i\0", 17), 4},
                                                     {std::string("btf:levels\0int\0", 15), -2}};
    for (const auto& [key, delta] : cases) {
        SCOPED_TRACE(key.substr(0, key.find('\0')) + " " + std::to_string(delta));
        std::string bytes = seed;
        growSize(bytes, key, delta);
        const fs::path file = dir / "p.btf.exr";
        writeAll(file, bytes);
        const std::string message = test::errorOf([&] { checkExrHeaders(file, "p"); });
        EXPECT_NE(message.find("which its value does not"), std::string::npos) << message;
    }
}

// The fuzzer's input: a channel list 18 bytes shorter than its size field, after which
// OpenEXR read a 1.8 GB attribute size.
TEST(ExrAttributeSize, TheFuzzedPackageIsRefusedAtItsChannelList) {
    const fs::path file = test::sourcePath(
        "tests/fuzz/crashers/package/timeout-3657f51e45edb81c4cbb446a1d676e7601463f67");
    const std::string message = test::errorOf([&] { checkExrHeaders(file, "p"); });
    EXPECT_NE(message.find("attribute 'channels' of type chlist says it holds 73 bytes"),
              std::string::npos)
        << message;
}

}  // namespace
