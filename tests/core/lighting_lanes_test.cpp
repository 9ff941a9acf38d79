// The lighting models' light parts in lanes of several lights (core/lighting_lanes.h) against
// the one-light functions (core/lighting.h), bit for bit, on random and adversarial inputs:
// the synthesizer shades its lights in lanes, and its images must not change.
#include "core/lighting_lanes.h"

#include "random_directions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace btf {
namespace {

using glm::vec3;
using glm::vec4;
namespace lanes = glsl::lanes;
constexpr int kLanes = lanes::kLightLanes;

uint32_t bits(float x) {
    uint32_t u;
    std::memcpy(&u, &x, sizeof u);
    return u;
}

using test::randomUnit;

// Directions that meet the models' special cases: along n, in n's tangent plane (grazing,
// either side), a hair above and below it, v itself, -v (no half vector), and n mirrored.
std::vector<vec3> adversarialLights(const vec3& n, const vec3& v, std::mt19937& rng) {
    vec3 t = glm::cross(n, randomUnit(rng));
    t = glm::normalize(glm::length(t) > 1e-3f ? t : glm::cross(n, vec3(1.0f, 0.0f, 0.0f)));
    std::vector<vec3> out = {n, -n, t, -t, v, -v, 2.0f * glm::dot(n, v) * n - v};
    for (const float e : {1e-7f, 1e-5f, 1e-3f})
        for (const float s : {1.0f, -1.0f}) out.push_back(glm::normalize(t + s * e * n));
    return out;
}

struct Case {
    vec3 n, v;
    vec4 td, ts;
    std::vector<vec3> lights;
};

// Random shading points with textures across and beyond their ranges (sigma 0 to pi/2,
// roughness 0 to 1, shininess 0 to 1e4, colours and F0 outside [0, 1]), the view sometimes
// grazing or below the horizon, each with random and adversarial lights.
std::vector<Case> cases() {
    std::mt19937 rng(20261221);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const float sigmas[] = {0.0f, 1e-4f, 0.3f, 1.5707964f};
    const float roughnesses[] = {0.0f, 1e-4f, 0.02f, 0.3f, 1.0f};
    const float shininesses[] = {0.0f, 1.0f, 64.0f, 1e4f};
    std::vector<Case> out;
    for (int i = 0; i < 400; ++i) {
        Case c;
        c.n = randomUnit(rng);
        c.v = randomUnit(rng);
        if (i % 7 == 0) c.v = glm::normalize(c.v - glm::dot(c.v, c.n) * c.n + 1e-6f * c.n);
        if (i % 11 == 0) c.v = c.n;
        const float colour = i % 13 == 0 ? -0.5f : i % 17 == 0 ? 1.5f : unit(rng);
        c.td = vec4(colour, unit(rng), unit(rng), sigmas[i % 4]);
        const float spec_w = i % 2 == 0 ? roughnesses[i % 5] : shininesses[i % 4];
        c.ts = vec4(unit(rng), colour, unit(rng), spec_w);
        c.lights = adversarialLights(c.n, c.v, rng);
        for (int k = 0; k < 29; ++k) c.lights.push_back(randomUnit(rng));
        out.push_back(c);
    }
    return out;
}

std::string describe(const Case& c, const vec3& l, int channel) {
    std::ostringstream s;
    s.precision(9);
    s << "n (" << c.n.x << ", " << c.n.y << ", " << c.n.z << ") v (" << c.v.x << ", " << c.v.y
      << ", " << c.v.z << ") l (" << l.x << ", " << l.y << ", " << l.z << ") td.w " << c.td.w
      << " ts.w " << c.ts.w << " channel " << channel;
    return s.str();
}

// Every function's lanes against its one-light form, kLanes lights of a case at a time (the
// lights rotate through the lanes, so each meets every lane position).
template <class OneLight, class Lanes>
void expectLanesMatch(const char* name, OneLight one, Lanes in_lanes) {
    int compared = 0, mismatches = 0;
    for (const Case& c : cases()) {
        const int count = int(c.lights.size());
        for (int first = 0; first < count; ++first) {
            lanes::lvec3 l;
            vec3 each[kLanes];
            for (int k = 0; k < kLanes; ++k) {
                each[k] = c.lights[size_t((first + k) % count)];
                l.x.v[k] = each[k].x;
                l.y.v[k] = each[k].y;
                l.z.v[k] = each[k].z;
            }
            const lanes::lvec3 r = in_lanes(c, l);
            for (int k = 0; k < kLanes; ++k) {
                const vec3 want = one(c, each[k]);
                const vec3 got = r[k];
                for (int ch = 0; ch < 3; ++ch) {
                    ++compared;
                    if (bits(got[ch]) == bits(want[ch])) continue;
                    if (++mismatches <= 5)
                        ADD_FAILURE()
                            << name << ": lane " << k << " gives " << got[ch] << ", one light "
                            << want[ch] << " at " << describe(c, each[k], ch);
                }
            }
        }
    }
    EXPECT_EQ(mismatches, 0) << name << ": of " << compared;
    // 400 cases x 42 lights x 4 lanes x 3 channels: the loops ran over what they should.
    EXPECT_EQ(compared, 201600);
}

TEST(LightingLanes, LambertMatchesOneLightBitForBit) {
    expectLanesMatch(
        "lambert",
        [](const Case& c, const vec3& l) { return glsl::lambertReflectance(c.n, l, c.td); },
        [](const Case& c, const lanes::lvec3& l) {
            return lanes::lambertReflectance(c.n, l, c.td);
        });
}

TEST(LightingLanes, OrenNayarMatchesOneLightBitForBit) {
    expectLanesMatch(
        "oren-nayar",
        [](const Case& c, const vec3& l) { return glsl::orenNayarReflectance(c.n, l, c.v, c.td); },
        [](const Case& c, const lanes::lvec3& l) {
            return lanes::orenNayarLight(glsl::orenNayarView(c.n, c.v, c.td), c.n, l);
        });
}

TEST(LightingLanes, BlinnPhongMatchesOneLightBitForBit) {
    expectLanesMatch(
        "blinn-phong",
        [](const Case& c, const vec3& l) { return glsl::blinnPhongReflectance(c.n, l, c.v, c.ts); },
        [](const Case& c, const lanes::lvec3& l) {
            return lanes::blinnPhongReflectance(c.n, l, c.v, c.ts);
        });
}

TEST(LightingLanes, CookTorranceMatchesOneLightBitForBit) {
    expectLanesMatch(
        "cook-torrance",
        [](const Case& c, const vec3& l) {
            return glsl::cookTorranceReflectance(c.n, l, c.v, c.ts);
        },
        [](const Case& c, const lanes::lvec3& l) {
            return lanes::cookTorranceLight(glsl::cookTorranceView(c.n, c.v, c.ts), c.n, l, c.v);
        });
}

// The lanes' own operations follow GLM where SSE's differ: min and max at signed zeros.
TEST(LightingLanes, MinAndMaxKeepGlmsChoiceAtSignedZeros) {
    const lanes::lfloat neg(-0.0f), pos(0.0f);
    for (int k = 0; k < kLanes; ++k) {
        EXPECT_EQ(bits(lanes::min(neg, pos)[k]), bits(glm::min(-0.0f, 0.0f)));
        EXPECT_EQ(bits(lanes::min(pos, neg)[k]), bits(glm::min(0.0f, -0.0f)));
        EXPECT_EQ(bits(lanes::max(neg, pos)[k]), bits(glm::max(-0.0f, 0.0f)));
        EXPECT_EQ(bits(lanes::max(pos, neg)[k]), bits(glm::max(0.0f, -0.0f)));
    }
}

}  // namespace
}  // namespace btf
