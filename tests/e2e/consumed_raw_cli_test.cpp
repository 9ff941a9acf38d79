// btf-synth's stage 2 takes the raw BTF's memory over when nothing needs the raw BTF after
// it (synth/stage2.h runStage2Consuming): without --stats, after --raw-out, with --from-raw.
// With --stats it keeps the raw BTF whole for the error pass. All give the same package, bit
// for bit.
#include "core/package.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

using namespace btf;
namespace fs = std::filesystem;

namespace {

void expectSameData(const Image& a, const Image& b, const char* part) {
    ASSERT_EQ(a.width, b.width) << part;
    ASSERT_EQ(a.height, b.height) << part;
    ASSERT_EQ(a.channels, b.channels) << part;
    ASSERT_EQ(a.data.size(), b.data.size()) << part;
    EXPECT_EQ(std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)), 0) << part;
}

void expectSamePackage(const fs::path& a, const fs::path& b) {
    const Package p = readPackage(a), q = readPackage(b);
    expectSameData(p.eigen, q.eigen, "eigen");
    expectSameData(p.weight, q.weight, "weight");
    expectSameData(p.mean, q.mean, "mean");
    expectSameData(p.index, q.index, "index");
    expectSameData(p.index_weight, q.index_weight, "index_weight");
    expectSameData(p.relief, q.relief, "relief");
}

TEST(ConsumedRawCli, EveryStage2FlowGivesTheSamePackage) {
    const fs::path dir = test::tempDir("consumed_raw_cli");
    const std::string synth = test::binPath("btf-synth").string();
    // 4 spp: partly covered texels on level 0, so the weighted passes run there too.
    const std::string run = synth + " " + test::sourcePath("scenes/stones.json").string() +
                            " --set btf.resolution=16 --set btf.spp=4 --set btf.storage=float -q ";
    std::string log;
    ASSERT_EQ(test::runCommand(run + "-o " + (dir / "kept.btf.exr").string() + " --stats " +
                                   (dir / "s.json").string(),
                               &log),
              0)
        << log;
    ASSERT_EQ(test::runCommand(run + "-o " + (dir / "consumed.btf.exr").string(), &log), 0) << log;
    ASSERT_EQ(test::runCommand(run + "-o " + (dir / "after_raw.btf.exr").string() + " --raw-out " +
                                   (dir / "raw.exr").string(),
                               &log),
              0)
        << log;
    ASSERT_EQ(test::runCommand(run + "--from-raw " + (dir / "raw.exr").string() + " -o " +
                                   (dir / "from_raw.btf.exr").string(),
                               &log),
              0)
        << log;
    expectSamePackage(dir / "kept.btf.exr", dir / "consumed.btf.exr");
    expectSamePackage(dir / "kept.btf.exr", dir / "after_raw.btf.exr");
    expectSamePackage(dir / "kept.btf.exr", dir / "from_raw.btf.exr");
    // --stats still has its error figures: the kept raw BTF was compared.
    EXPECT_NE(test::readFile(dir / "s.json").find("\"image_mse\""), std::string::npos);
}

}  // namespace
