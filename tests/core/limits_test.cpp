// The limits table (core/limits.h) at the scene door: each limit's min - 1, min, max and
// max + 1 go through --set overrides into the scene reader, which admits exactly the values
// inside with no error and refuses the others with one line naming the key. (The package
// reader's side: tests/synth/package_test.cpp, ReaderChecksTheLimitsTable.)
#include "core/limits.h"

#include "core/image.h"
#include "core/scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace btf {
namespace {

struct Door {
    std::function<std::vector<std::string>(int64_t)> overrides;
    std::string needle;  // what the refusal names
};

std::string text(int64_t v) {
    return std::to_string(v);
}

// How each limit's value enters a scene, by the limit's key.
const std::map<std::string, Door>& doors() {
    static const std::map<std::string, Door> table = {
        {kResolution.key,
         {[](int64_t v) { return std::vector<std::string>{"btf.resolution=" + text(v)}; },
          "btf.resolution"}},
        {kSpp.key,
         {[](int64_t v) { return std::vector<std::string>{"btf.spp=" + text(v)}; }, "btf.spp"}},
        {kComponents.key,
         {[](int64_t v) {
              return std::vector<std::string>{"btf.components=[" + text(v) + ",4,4]"};
          },
          "btf.components"}},
        {kImputePasses.key,
         {[](int64_t v) { return std::vector<std::string>{"btf.border=impute-" + text(v)}; },
          "btf.border"}},
        {kBounces.key,
         {[](int64_t v) { return std::vector<std::string>{"interreflection.bounces=" + text(v)}; },
          "interreflection.bounces"}},
        {kBounceSamples.key,
         {[](int64_t v) { return std::vector<std::string>{"interreflection.samples=" + text(v)}; },
          "interreflection.samples"}},
        // A texture other than the height map: generated, it has the height map's size (one
        // row of 2 keeps that cheap); 1 x 1 comes from a file (a generated one would differ
        // from the height map).
        {kTextureSize.key,
         {[](int64_t v) {
              if (v == 1) {
                  const auto file = test::tempDir("limits-texture") / "one.exr";
                  writeImage(file, Image(1, 1, 3, 0.25f));
                  return std::vector<std::string>{R"(ambient={"file":")" + file.string() + "\"}"};
              }
              const std::string w = text(v);
              return std::vector<std::string>{
                  R"(height={"generator":"plane","size":[)" + text(std::max<int64_t>(v, 2)) +
                      ",2]}",
                  R"(ambient={"generator":"plane","size":[)" + w + ",2]}"};
          },
          ".size"}},
        {kHeightSize.key,
         {[](int64_t v) {
              return std::vector<std::string>{R"(height={"generator":"plane","size":[)" + text(v) +
                                              ",2]}"};
          },
          "height"}},
        {kBaseRepeat.key,
         {[](int64_t v) {
              return std::vector<std::string>{
                  "tiled=true",
                  R"(base={"shape":"torus","params":{"repeat":[)" + text(v) + ",1]}}"};
          },
          "base.params.repeat"}},
    };
    return table;
}

TEST(Limits, SceneReaderAdmitsExactlyTheRangeOfEveryLimit) {
    for (const Limit& limit : kLimits) {
        const auto door = doors().find(limit.key);
        ASSERT_NE(door, doors().end()) << limit.key << " has no way into a scene in this test";
        for (const int64_t v : {limit.min - 1, limit.min, limit.max, limit.max + 1}) {
            SCOPED_TRACE(std::string(limit.key) + " = " + text(v));
            const std::vector<std::string> overrides = door->second.overrides(v);
            const std::string message = test::errorOf([&] {
                sceneFromJson(nlohmann::json{{"version", 1}}, {}, overrides);
            });
            if (limit.admits(v)) {
                EXPECT_EQ(message, "");
            } else {
                ASSERT_NE(message, "") << "accepted";
                EXPECT_NE(message.find(door->second.needle), std::string::npos) << message;
                EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
            }
        }
    }
}

TEST(Limits, ResolutionIsAPowerOfTwoInside) {
    const std::string message = test::errorOf([] {
        sceneFromJson(nlohmann::json{{"version", 1}}, {}, {"btf.resolution=48"});
    });
    EXPECT_NE(message.find("btf.resolution"), std::string::npos) << message;
    EXPECT_NE(message.find("power of two"), std::string::npos) << message;
}

}  // namespace
}  // namespace btf
