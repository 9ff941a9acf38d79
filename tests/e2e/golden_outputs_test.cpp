// Refactoring guard: the pixel data of every package part, of btf-synth --image EXRs and of
// btf-view headless EXRs, for a few small scenes, hashed and compared with
// tests/golden/outputs.json (recorded before a refactoring; headers may gain attributes, pixels
// may not change). A change that is meant to alter outputs regenerates the fixture:
//   BTF_GOLDEN_UPDATE=1 build/bin/test_e2e_golden_outputs_test
// and says so in its commit. Bit-identity holds for one CPU vector width: Embree and llvmpipe
// pick their code paths by it, so the fixture holds the hashes per width ("avx512", "avx2",
// "sse") and a machine compares its own width's; the update rewrites only that one (a
// change meant to alter outputs then leaves the other widths' to be re-recorded on such a
// CPU: the test says so).
#include "test_util.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace btf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// FNV-1a over the bytes of the float pixels: any changed bit changes the hash.
std::string hashBytes(const std::vector<float>& data) {
    uint64_t h = 14695981039346656037ull;
    const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
    for (size_t i = 0; i < data.size() * sizeof(float); ++i) {
        h ^= bytes[i];
        h *= 1099511628211ull;
    }
    std::ostringstream s;
    s << std::hex << h;
    return s.str();
}

// Every part of an EXR file: its name (or index) -> "WxHxC:hash" of its float pixels.
std::map<std::string, std::string> hashParts(const fs::path& file) {
    std::map<std::string, std::string> parts;
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) {
        ADD_FAILURE() << "cannot open " << file << ": " << OIIO::geterror();
        return parts;
    }
    for (int s = 0; in->seek_subimage(s, 0); ++s) {
        const OIIO::ImageSpec& spec = in->spec();
        std::vector<float> pixels(size_t(spec.width) * spec.height * spec.nchannels);
        if (!in->read_image(s, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data())) {
            ADD_FAILURE() << "cannot read part " << s << " of " << file;
            continue;
        }
        std::string name = spec.get_string_attribute("name");
        if (name.empty()) name = std::to_string(s);
        std::ostringstream v;
        v << spec.width << "x" << spec.height << "x" << spec.nchannels << ":" << hashBytes(pixels);
        parts[name] = v.str();
    }
    return parts;
}

// The vector width that selects Embree's and llvmpipe's code paths on this CPU.
std::string vectorWidth() {
    std::ifstream cpuinfo("/proc/cpuinfo");
    std::string line;
    bool avx2 = false, avx512 = false;
    while (std::getline(cpuinfo, line)) {
        if (line.rfind("flags", 0) != 0) continue;
        avx2 = line.find(" avx2") != std::string::npos;
        avx512 = line.find(" avx512f") != std::string::npos;
        break;
    }
    return avx512 ? "avx512" : avx2 ? "avx2" : "sse";
}

struct Case {
    std::string name;                 // output key
    std::string scene;                // scenes/NAME.json
    std::string settings;             // --set flags
    std::vector<std::string> images;  // btf-synth --image pairs
    std::vector<std::string> views;   // btf-view --headless flag sets
};

const std::vector<Case>& cases() {
    static const std::vector<Case> all = {
        {"plane",
         "plane",
         "",
         {"0,0:30,45", "51,120:68,300"},
         {"--mode relief --view 30,45 --light 40,0", "--mode btf --view 30,45 --light 40,0",
          "--rectified --view 34,60 --light 17,0"}},
        {"stones",
         "stones",
         "--set btf.resolution=16 --set btf.spp=1",
         {"0,0:30,45", "68,200:51,20", "85,10:0,0"},
         {"--mode relief --view 40,30 --light 30,200", "--mode btf --view 40,30 --light 30,200",
          "--mode mixed --view 60,10 --light 50,90 --distance 2",
          "--mode btf --interp nearest --view 40,30 --light 30,200",
          "--mode btf --interp mean --filter nearest --view 20,70 --light 60,10",
          "--mode relief --texture-filter mipmap --view 40,30 --light 30,200 --distance 3",
          "--rectified --view 51,40 --light 34,100"}},
        {"stones_fit",
         "stones",
         "--set btf.resolution=16 --set btf.spp=1 --set btf.mean=fit",
         {},
         {"--mode btf --interp fit --view 40,30 --light 30,200"}},
        {"torus",
         "torus",
         "--set btf.resolution=8",
         {"30,20:40,10"},
         {"--mode relief --view 30,20 --light 40,10", "--mode btf --view 30,20 --light 40,10",
          "--mode mixed --view 60,120 --light 20,250"}},
    };
    return all;
}

// Runs every case into `dir` and returns { case: { output: { part: hash } } }.
json runCases(const fs::path& dir) {
    json out;
    const std::string synth = test::binPath("btf-synth").string();
    const std::string view = test::binPath("btf-view").string();
    for (const Case& c : cases()) {
        const std::string scene = test::sourcePath("scenes/" + c.scene + ".json").string();
        // The fixture holds float packages: compact storage (the default) rounds the inputs.
        const std::string settings = "--set btf.storage=float " + c.settings;
        const fs::path package = dir / (c.name + ".btf.exr");
        std::string log;
        const std::string cmd = synth + " " + scene + " " + settings + " -q -o " + package.string();
        EXPECT_EQ(test::runCommand(cmd, &log), 0) << cmd << "\n" << log;
        out[c.name]["package"] = hashParts(package);
        for (size_t i = 0; i < c.images.size(); ++i) {
            const fs::path image = dir / (c.name + "_image" + std::to_string(i) + ".exr");
            const std::string icmd = synth + " " + scene + " " + settings + " -q --image " +
                                     c.images[i] + " -o " + image.string();
            EXPECT_EQ(test::runCommand(icmd, &log), 0) << icmd << "\n" << log;
            out[c.name]["image " + c.images[i]] = hashParts(image);
        }
        for (size_t i = 0; i < c.views.size(); ++i) {
            const fs::path image = dir / (c.name + "_view" + std::to_string(i) + ".exr");
            const std::string vcmd = view + " " + package.string() +
                                     " --headless -q --size 64x64 " + c.views[i] + " -o " +
                                     image.string();
            EXPECT_EQ(test::runCommand(vcmd, &log), 0) << vcmd << "\n" << log;
            out[c.name]["view " + c.views[i]] = hashParts(image);
        }
    }
    return out;
}

TEST(GoldenOutputs, PixelsMatchTheRecordedHashes) {
    const fs::path fixture = test::sourcePath("tests/golden/outputs.json");
    const std::string width = vectorWidth();
    json recorded = json::object();
    if (std::ifstream in(fixture); in) recorded = json::parse(in);
    const json got = runCases(test::tempDir("golden"));
    if (std::getenv("BTF_GOLDEN_UPDATE")) {
        recorded["by_vector_width"][width] = got;
        std::ofstream(fixture) << recorded.dump(2) << "\n";
        GTEST_SKIP() << "fixture rewritten for " << width << " CPUs: " << fixture;
    }
    ASSERT_TRUE(recorded.contains("by_vector_width")) << "missing fixture " << fixture;
    if (!recorded["by_vector_width"].contains(width))
        GTEST_SKIP() << "no hashes recorded for " << width
                     << " CPUs (bit-identity holds per vector width): record them with "
                        "BTF_GOLDEN_UPDATE=1 on such a machine";
    const json& want = recorded["by_vector_width"][width];
    for (const auto& [name, outputs] : want.items())
        for (const auto& [output, parts] : outputs.items())
            for (const auto& [part, hash] : parts.items()) {
                const auto* g = got.contains(name) && got[name].contains(output) &&
                                        got[name][output].contains(part)
                                    ? &got[name][output][part]
                                    : nullptr;
                EXPECT_TRUE(g && *g == hash)
                    << name << " / " << output << " / part " << part << ": want " << hash
                    << ", got " << (g ? g->dump() : "nothing");
            }
    // nothing new appeared unrecorded (a new output belongs in the fixture)
    for (const auto& [name, outputs] : got.items())
        for (const auto& [output, parts] : outputs.items())
            EXPECT_TRUE(want.contains(name) && want[name].contains(output))
                << "unrecorded output " << name << " / " << output;
}

}  // namespace
}  // namespace btf
