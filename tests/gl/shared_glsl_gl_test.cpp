// The GLSL build of the code the GPU and the CPU share (core/shared_glsl.h: grid sampling,
// the fitted mean, the relief stepping rules, the ray lift, the relief map's cells, the
// rectifying projection, the direction set), run in compute shaders on the headless EGL
// context (Mesa llvmpipe in CI), against the C++ functions the synthesizer and the package
// reader call (Texture::sample, evalMeanFit, glsl::* in relief_trace.cpp, ReliefMap,
// RectifyingProjection, nearestDirection).
#include "core/math.h"
#include "core/package.h"
#include "core/projection.h"
#include "core/relief_map.h"
#include "core/scene.h"
#include "core/shared_glsl.h"
#include "gl/gl_compute.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace btf {
namespace {

using glm::vec3;
using glm::vec4;

uint32_t bitsOf(float x) {
    uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

// Distance in units in the last place between two finite floats of any sign (0 for +0, -0).
double ulpDistance(float a, float b) {
    auto ordered = [](float x) {
        const int64_t magnitude = int64_t(bitsOf(x) & 0x7fffffffu);
        return bitsOf(x) >> 31 ? -magnitude : magnitude;
    };
    return double(std::llabs(ordered(a) - ordered(b)));
}

bool sameBits(float a, float b) {
    return bitsOf(a) == bitsOf(b) || (a == 0.0f && b == 0.0f);
}

class SharedGlslGl : public test::GlContextTest {};

// ---------------------------------------------------------------------------------------
// Grid sampling: grid.glsl gridSample (the shaders' sampleGrid) vs Texture::sample.

const char* const kGridHead = R"(#include "grid.glsl"
struct Input { vec4 uv; };  // x u, y v, z tiled
layout(binding = 0) uniform sampler2D map;
)";
const char* const kGridBody = "outputs[i] = gridSample(map, p.uv.xy, p.uv.z != 0.0);\n";

// Coordinates that meet every branch: random ones in and beyond the unit square, the sample
// positions of both conventions and their neighbouring floats, the edges, far-away and
// non-finite values.
std::vector<float> gridCoordinates(int texels, std::mt19937& rng) {
    std::uniform_real_distribution<float> wide(-1.5f, 2.5f);
    const float inf = std::numeric_limits<float>::infinity();
    const float one_below = std::nextafter(1.0f, 0.0f), zero_below = std::nextafter(0.0f, -1.0f);
    std::vector<float> out = {0.0f,  -0.0f, 1.0f,          one_below, zero_below, 1e7f,
                              -1e7f, 1e30f, std::nanf(""), inf,       -inf};
    for (int i = 0; i <= texels; ++i) {
        for (const float t :
             {float(i) / float(std::max(texels - 1, 1)), float(i) / float(texels)}) {
            out.insert(out.end(), {t, std::nextafter(t, -inf), std::nextafter(t, inf), t - 1.0f});
        }
    }
    for (int n = 0; n < 256; ++n) out.push_back(wide(rng));
    return out;
}

GLuint uploadRgba(const Image& image) {
    GLuint texture = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &texture);
    glTextureStorage2D(texture, 1, GL_RGBA32F, image.width, image.height);
    // file row j = GL row j, as runtime/textures.h uploads the package's parts
    glTextureSubImage2D(texture, 0, 0, 0, image.width, image.height, GL_RGBA, GL_FLOAT,
                        image.data.data());
    glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return texture;
}

TEST_F(SharedGlslGl, GridSampleMatchesTextureSample) {
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> value(-1.0f, 2.0f);
    const int sizes[][2] = {{1, 1}, {1, 5}, {2, 2}, {3, 7}, {16, 9}, {64, 33}};
    long compared = 0, differing = 0;
    double worst_ulps = 0.0;
    for (const auto& size : sizes) {
        Texture texture;
        texture.image = Image(size[0], size[1], 4);
        for (float& x : texture.image.data) x = value(rng);
        std::vector<vec4> inputs;
        const std::vector<float> us = gridCoordinates(size[0], rng);
        const std::vector<float> vs = gridCoordinates(size[1], rng);
        for (size_t n = 0; n < us.size() * 4; ++n) {
            // every u with several v, both conventions
            inputs.emplace_back(us[n % us.size()], vs[(n * 7 + n / us.size()) % vs.size()],
                                float(n % 2), 0.0f);
        }
        const GLuint id = uploadRgba(texture.image);
        const std::vector<vec4> gpu = test::runComputeShader(
            *context_, "grid_test", test::computeShader(kGridHead, kGridBody), inputs, 1,
            [&](const GlProgram&) { glBindTextureUnit(0, id); });
        glDeleteTextures(1, &id);
        for (size_t n = 0; n < inputs.size(); ++n) {
            float cpu[4] = {0, 0, 0, 0};
            texture.sample(inputs[n].x, inputs[n].y, inputs[n].z != 0.0f, cpu);
            for (int c = 0; c < 4; ++c) {
                ++compared;
                const float b = gpu[n][c];
                ASSERT_TRUE(std::isfinite(cpu[c]) && std::isfinite(b))
                    << size[0] << "x" << size[1] << " at " << inputs[n].x << ", " << inputs[n].y;
                if (sameBits(cpu[c], b)) continue;
                ++differing;
                worst_ulps = std::max(worst_ulps, ulpDistance(cpu[c], b));
                if (differing <= 10) {
                    ADD_FAILURE() << size[0] << "x" << size[1] << " (u, v) = (" << inputs[n].x
                                  << ", " << inputs[n].y << ") tiled " << inputs[n].z << " channel "
                                  << c << ": C++ " << cpu[c] << " GLSL " << b;
                }
            }
        }
    }
    std::printf("grid: %ld values, %ld differ, worst %.0f ulps\n", compared, differing, worst_ulps);
    // Bit-exact: subtractions, products and float <-> int conversions, each rounded once in
    // both builds, and texelFetch returns the stored floats.
    EXPECT_EQ(differing, 0);
}

// ---------------------------------------------------------------------------------------
// The fitted mean: mean_fit.glsl meanFit (the shaders' fittedMean) vs evalMeanFit.

struct alignas(16) MeanFitInput {
    vec4 ka, kd, ks, s, l, v;  // s.x = shininess
};
static_assert(sizeof(MeanFitInput) == 6 * 16, "std430 array stride of the shader's Input");

const char* const kMeanFitHead = R"(#include "mean_fit.glsl"
struct Input { vec4 ka; vec4 kd; vec4 ks; vec4 s; vec4 l; vec4 v; };
)";
const char* const kMeanFitBody =
    "outputs[i] = vec4(meanFit(p.ka.xyz, p.kd.xyz, p.ks.xyz, p.s.x, p.l.xyz, p.v.xyz), 0.0);\n";

// Uniform on the sphere: cos(theta) uniform in [-1, 1].
vec3 randomUnit(std::mt19937& rng) {
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    return sphericalDirection(std::acos(2.0f * unit(rng) - 1.0f), 2.0f * kPi * unit(rng));
}

// The 81 x 81 direction pairs the package's table holds, then random and adversarial pairs:
// v = -l (no half vector), v = l, lights below the horizon, h = n; fits over the whole
// shininess range with Cb, Cr coefficients of either sign.
std::vector<MeanFitInput> meanFitInputs(std::mt19937& rng) {
    std::uniform_real_distribution<float> coefficient(-0.5f, 1.5f), unit(0.0f, 1.0f);
    std::vector<MeanFitInput> inputs;
    for (int n = 0; n < kDirectionCount * kDirectionCount + 4096; ++n) {
        MeanFitInput in;
        in.ka = vec4(coefficient(rng), coefficient(rng), coefficient(rng), 0.0f);
        in.kd = vec4(coefficient(rng), coefficient(rng), coefficient(rng), 0.0f);
        in.ks = vec4(coefficient(rng), coefficient(rng), coefficient(rng), 0.0f);
        const int p = n % 5;
        const float s = p == 0   ? kMinFitShininess
                        : p == 1 ? kMaxFitShininess
                                 : kMinFitShininess * std::pow(kMaxFitShininess, unit(rng));
        in.s = vec4(s, 0.0f, 0.0f, 0.0f);
        vec3 l, v;
        if (n < kDirectionCount * kDirectionCount) {
            l = direction(n % kDirectionCount).vector();
            v = direction(n / kDirectionCount).vector();
        } else {
            l = randomUnit(rng);
            switch (n % 6) {
                case 0:
                    v = -l;
                    break;
                case 1:
                    v = l;
                    break;
                case 2:
                    v = vec3(-l.x, -l.y, l.z);
                    break;  // h = n
                case 3:
                    l.z = -std::abs(l.z);
                    v = randomUnit(rng);
                    break;
                default:
                    v = randomUnit(rng);
                    break;
            }
        }
        in.l = vec4(l, 0.0f);
        in.v = vec4(v, 0.0f);
        inputs.push_back(in);
    }
    return inputs;
}

TEST_F(SharedGlslGl, MeanFitMatchesEvalMeanFit) {
    std::mt19937 rng(22);
    const std::vector<MeanFitInput> inputs = meanFitInputs(rng);
    const std::vector<vec4> gpu = test::runComputeShader(
        *context_, "mean_fit_test", test::computeShader(kMeanFitHead, kMeanFitBody), inputs, 1);
    long differing = 0, failures = 0;
    double worst_ratio = 0.0, worst_relative = 0.0;
    for (size_t n = 0; n < inputs.size(); ++n) {
        const MeanFitInput& p = inputs[n];
        const MeanFit fit{vec3(p.ka), vec3(p.kd), vec3(p.ks), p.s.x};
        const vec3 cpu = evalMeanFit(fit, vec3(p.l), vec3(p.v));
        const float n_dot_l = glm::clamp(p.l.z, 0.0f, 1.0f);
        const vec3 h = glm::normalize(vec3(p.l) + vec3(p.v));
        const float n_dot_h = std::isfinite(h.z) ? glm::clamp(h.z, 0.0f, 1.0f) : 1.0f;
        const float specular = std::pow(n_dot_h, p.s.x);
        for (int c = 0; c < 3; ++c) {
            const double a = cpu[c], b = gpu[n][c];
            ASSERT_TRUE(std::isfinite(b)) << "input " << n;
            if (sameBits(cpu[c], gpu[n][c])) continue;
            ++differing;
            // Tolerance: the sum's rounding, a few ulps of its largest term (2^-21 of
            // |ka| + |kd| n.l + |ks| p), plus the specular term's own: n.h may differ by an ulp
            // or two (llvmpipe's length and division round differently), which the exponent
            // multiplies by s (s 2^-22 relative), and GLSL's pow need only be accurate to a
            // few ulps of exp2(s log2 n.h) (GLSL 4.50 section 4.7.1: 2^-20 (1 + |s log2 n.h|)
            // relative, log2's error scaled by the exponent).
            const double terms =
                std::abs(p.ka[c]) + std::abs(p.kd[c]) * n_dot_l + std::abs(p.ks[c]) * specular;
            const double exponent = n_dot_h > 0.0f ? std::abs(p.s.x * std::log2(n_dot_h)) : 0.0;
            const double pow_error =
                std::abs(p.ks[c]) * specular * (p.s.x * 0x1p-22 + 0x1p-20 * (1.0 + exponent));
            const double tolerance = 0x1p-21 * terms + pow_error;
            const double error = std::abs(a - b);
            worst_ratio = std::max(worst_ratio, error / tolerance);
            if (terms > 0.0) worst_relative = std::max(worst_relative, error / terms);
            if (error > tolerance && ++failures <= 10) {
                ADD_FAILURE() << "input " << n << " channel " << c << " s " << p.s.x << ": C++ "
                              << a << " GLSL " << b << " tolerance " << tolerance;
            }
        }
    }
    std::printf(
        "mean fit: %zu values, %ld differ, max error / (sum of |terms|) %.3g, max "
        "error / tolerance %.3g\n",
        inputs.size() * 3, differing, worst_relative, worst_ratio);
    EXPECT_EQ(failures, 0);
}

// ---------------------------------------------------------------------------------------
// Relief stepping rules (relief_step.glsl) and the ray lift (shared_constants.glsl).

struct alignas(16) StepInput {
    vec4 entry, direction;  // steppableRay
    vec4 step;              // minConeStep(x run, y fall, z spacing); coneStep(w cone, ...)
    vec4 more;              // x gap, y min_dt, z t, w t_bottom
    vec4 height;            // x z for rayHeight, y depth for rayLift
    vec4 exit_p, exit_d;    // squareExit(p xyz, d xyz, side p.w, t d.w)
};
static_assert(sizeof(StepInput) == 7 * 16, "std430 array stride of the shader's Input");

const char* const kStepHead = R"(#include "relief_step.glsl"
#include "shared_constants.glsl"
struct Input { vec4 entry; vec4 direction; vec4 step; vec4 more; vec4 height; vec4 exit_p; vec4 exit_d; };
)";
const char* const kStepBody = R"(
    outputs[2u * i] = vec4(steppableRay(p.entry.xyz, p.direction.xyz) ? 1.0 : 0.0,
                           minConeStep(p.step.x, p.step.y, p.step.z),
                           coneStep(p.step.w, p.more.x, p.step.x, p.step.y, p.more.y),
                           rayHeight(p.more.z, p.more.w, p.height.x));
    outputs[2u * i + 1u] = vec4(rayLift(p.height.y),
                                squareExit(p.exit_p.xyz, p.exit_d.xyz, p.exit_p.w, p.exit_d.w), 0.0, 0.0);
)";

std::vector<StepInput> stepInputs(std::mt19937& rng) {
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    auto logUniform = [&](float lo, float hi) { return lo * std::pow(hi / lo, unit(rng)); };
    const float inf = std::numeric_limits<float>::infinity(), nan = std::nanf("");
    const float no_limit = glsl::kHuge;  // traceRelief's t_limit for primary rays
    // direction.z and one other component of every kind steppableRay tells apart
    const float zs[] = {-1.0f, -1e-6f, -1e-11f, -1e-13f, 0.0f, -0.0f, 0.5f, -inf, nan, -1e-40f};
    const float others[] = {0.0f, 0.3f, -2.0f, 1e30f, inf, -inf, nan, 1e-40f};
    std::vector<StepInput> inputs;
    for (int n = 0; n < 8192; ++n) {
        StepInput in;
        const vec3 d = randomUnit(rng);
        in.entry = vec4(unit(rng), unit(rng), 0.1f * unit(rng), 0.0f);
        in.direction = vec4(d.x, d.y, -std::abs(d.z), 0.0f);
        if (n % 2 == 0) in.direction.z = zs[(n / 2) % 10];
        if (n % 3 == 0) (n % 6 == 0 ? in.entry : in.direction)[(n / 3) % 3] = others[(n / 6) % 8];
        const float run = n % 7 == 0 ? 0.0f : logUniform(1e-6f, 10.0f);
        const float fall = logUniform(1e-9f, 10.0f);
        in.step = vec4(run, fall, 1.0f / float(2 + n % 4096), logUniform(1e-6f, 1.0f));
        const float t_bottom = logUniform(1e-3f, 1e3f);
        const float t = n % 5 == 0 ? t_bottom : t_bottom * 2.0f * unit(rng);
        in.more = vec4(logUniform(1e-8f, 1.0f), logUniform(1e-9f, 1e-2f), t, t_bottom);
        in.height = vec4(unit(rng), n % 11 == 0 ? 0.0f : logUniform(1e-3f, 10.0f), 0.0f, 0.0f);
        // a point in a square of side 1 to 8 and a direction with, now and then, a level axis
        const float side = float(1 + n % 8);
        vec3 e = randomUnit(rng);
        if (n % 4 == 1) e[n % 3 == 0 ? 0 : 1] = 0.0f;
        in.exit_p = vec4(side * unit(rng), side * unit(rng), unit(rng), side);
        in.exit_d = vec4(e, n % 3 == 0 ? no_limit : logUniform(1e-3f, 1e3f));
        inputs.push_back(in);
    }
    return inputs;
}

TEST_F(SharedGlslGl, ReliefStepRulesMatchCpp) {
    std::mt19937 rng(23);
    const std::vector<StepInput> inputs = stepInputs(rng);
    const std::vector<vec4> gpu = test::runComputeShader(
        *context_, "relief_step_test", test::computeShader(kStepHead, kStepBody), inputs, 2);
    const char* const names[6] = {"steppableRay", "minConeStep", "coneStep",
                                  "rayHeight",    "rayLift",     "squareExit"};
    long differing[6] = {0, 0, 0, 0, 0, 0}, steppable = 0;
    double worst_ulps[6] = {0, 0, 0, 0, 0, 0};
    for (size_t n = 0; n < inputs.size(); ++n) {
        const StepInput& p = inputs[n];
        const bool ok = glsl::steppableRay(vec3(p.entry), vec3(p.direction));
        steppable += ok;
        const float cpu[6] = {
            ok ? 1.0f : 0.0f,
            glsl::minConeStep(p.step.x, p.step.y, p.step.z),
            glsl::coneStep(p.step.w, p.more.x, p.step.x, p.step.y, p.more.y),
            glsl::rayHeight(p.more.z, p.more.w, p.height.x),
            glsl::rayLift(p.height.y),
            glsl::squareExit(vec3(p.exit_p), vec3(p.exit_d), p.exit_p.w, p.exit_d.w)};
        const float out[6] = {gpu[2 * n].x, gpu[2 * n].y,     gpu[2 * n].z,
                              gpu[2 * n].w, gpu[2 * n + 1].x, gpu[2 * n + 1].y};
        for (int k = 0; k < 6; ++k) {
            if (sameBits(cpu[k], out[k])) continue;
            ++differing[k];
            worst_ulps[k] = std::max(worst_ulps[k], ulpDistance(cpu[k], out[k]));
            if (differing[k] <= 5) {
                ADD_FAILURE() << names[k] << " input " << n << ": C++ " << cpu[k] << " GLSL "
                              << out[k] << " (direction " << p.direction.x << ", " << p.direction.y
                              << ", " << p.direction.z << ")";
            }
        }
    }
    for (int k = 0; k < 6; ++k) {
        std::printf("%s: %zu values, %ld differ, worst %.0f ulps\n", names[k], inputs.size(),
                    differing[k], worst_ulps[k]);
    }
    // both outcomes of the guard are exercised
    EXPECT_GT(steppable, 100);
    EXPECT_LT(steppable, long(inputs.size()) - 100);
    // Bit-exact: single comparisons, products, sums and quotients, each rounded once in both
    // builds, and the guard's NaN and infinity tests.
    for (int k = 0; k < 6; ++k) EXPECT_EQ(differing[k], 0) << names[k];
}

// ---------------------------------------------------------------------------------------
// The surface's cells (relief_cell.glsl): the relief shader's reliefCell, cellHeight,
// cellNormal and cellConeRatio vs ReliefMap::cellAt, heightAt, normalAt and coneRatioAlong.

const char* const kCellHead = R"(#include "relief_cell.glsl"
struct Input { vec4 uv; };  // xy (u, v), zw the horizontal direction
layout(binding = 0) uniform sampler2D relief_map;
uniform bool tiled;
)";
// relief_common.glsl reliefCell's texelFetch calls, with the map's convention as a uniform
const char* const kCellBody = R"(
    ivec2 size = textureSize(relief_map, 0);
    ivec2 t0, t1;
    Cell c;
    locateCell(p.uv.xy, size, tiled, t0, t1, c.fu, c.fv);
    c.t00 = texelFetch(relief_map, t0, 0);
    c.t10 = texelFetch(relief_map, ivec2(t1.x, t0.y), 0);
    c.t01 = texelFetch(relief_map, ivec2(t0.x, t1.y), 0);
    c.t11 = texelFetch(relief_map, t1, 0);
    vec2 spacing = vec2(reliefSpacingAxis(size.x, tiled), reliefSpacingAxis(size.y, tiled));
    outputs[3u * i] = vec4(cellHeight(c), cellConeRatio(c, spacing, p.uv.zw), c.fu, c.fv);
    outputs[3u * i + 1u] = vec4(cellNormal(c), 0.0);
    outputs[3u * i + 2u] = vec4(t0, t1);
)";

TEST_F(SharedGlslGl, ReliefCellMatchesReliefMap) {
    std::mt19937 rng(24);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const int sizes[][2] = {{2, 2}, {3, 7}, {16, 9}, {64, 33}};
    const char* const names[4] = {"cell", "heightAt", "coneRatioAlong", "normalAt"};
    long compared = 0, differing[4] = {0, 0, 0, 0}, failures[4] = {0, 0, 0, 0}, limited = 0;
    double worst_ulps[4] = {0, 0, 0, 0}, worst_error[4] = {0, 0, 0, 0};
    for (const auto& size : sizes) {
        for (const bool tiled : {false, true}) {
            // white noise: steep cells, so the 1 / rise limit of the cone ratio is met too
            Image height(size[0], size[1], 1);
            for (float& x : height.data) x = unit(rng);
            const ReliefMap map = buildReliefMap(height, 0.3f, tiled);
            std::vector<vec4> inputs;
            const std::vector<float> us = gridCoordinates(size[0], rng);
            const std::vector<float> vs = gridCoordinates(size[1], rng);
            for (size_t n = 0; n < us.size() * 4; ++n) {
                const float phi = 2.0f * kPi * unit(rng);
                // now and then a vertical ray's direction (0, 0)
                const glm::vec2 d = n % 9 == 0 ? glm::vec2(0.0f) : glm::vec2(cos(phi), sin(phi));
                inputs.emplace_back(us[n % us.size()], vs[(n * 7 + n / us.size()) % vs.size()], d.x,
                                    d.y);
            }
            const GLuint id = uploadRgba(map.texels);
            const std::vector<vec4> gpu = test::runComputeShader(
                *context_, "relief_cell_test", test::computeShader(kCellHead, kCellBody), inputs, 3,
                [&](const GlProgram& program) {
                    glBindTextureUnit(0, id);
                    glUniform1i(program.uniformLocation("tiled"), tiled ? 1 : 0);
                });
            glDeleteTextures(1, &id);
            for (size_t n = 0; n < inputs.size(); ++n) {
                const float u = inputs[n].x, v = inputs[n].y;
                const glm::vec2 d(inputs[n].z, inputs[n].w);
                const SurfaceCell cell = map.cellAt(u, v);
                const float cone = map.coneRatioAlong(u, v, d);
                limited += cone < std::min(std::min(map.texels.at(cell.c00.x, cell.c00.y, 1),
                                                    map.texels.at(cell.c10.x, cell.c10.y, 1)),
                                           std::min(map.texels.at(cell.c01.x, cell.c01.y, 1),
                                                    map.texels.at(cell.c11.x, cell.c11.y, 1)));
                const vec3 normal = map.normalAt(u, v);
                const float cpu[][4] = {
                    {float(cell.c00.x), float(cell.c00.y), float(cell.c11.x), float(cell.c11.y)},
                    {map.heightAt(u, v), cell.fu, cell.fv, 0.0f},
                    {cone, 0.0f, 0.0f, 0.0f},
                    {normal.x, normal.y, normal.z, 0.0f}};
                const vec4 out[] = {gpu[3 * n + 2],
                                    vec4(gpu[3 * n].x, gpu[3 * n].z, gpu[3 * n].w, 0.0f),
                                    vec4(gpu[3 * n].y, 0.0f, 0.0f, 0.0f), gpu[3 * n + 1]};
                for (int k = 0; k < 4; ++k) {
                    for (int c = 0; c < 4; ++c) {
                        ++compared;
                        if (sameBits(cpu[k][c], out[k][c])) continue;
                        ++differing[k];
                        worst_ulps[k] = std::max(worst_ulps[k], ulpDistance(cpu[k][c], out[k][c]));
                        const double error = std::abs(double(cpu[k][c]) - double(out[k][c]));
                        worst_error[k] = std::max(worst_error[k], error);
                        // Normals: llvmpipe's inversesqrt in normalize is not glm's 1 / sqrt
                        // (GLSL 4.50 section 4.7.1 allows 2 ulps); four of them (three vertex
                        // normals, the blend) on unit vectors: 8 ulps of 1, 2^-21.
                        if (k == 3 && error <= 0x1p-21) continue;
                        ++failures[k];
                        if (failures[k] <= 5) {
                            ADD_FAILURE()
                                << names[k] << " " << size[0] << "x" << size[1] << " tiled "
                                << tiled << " (u, v) = (" << u << ", " << v << ") component " << c
                                << ": C++ " << cpu[k][c] << " GLSL " << out[k][c];
                        }
                    }
                }
            }
        }
    }
    for (int k = 0; k < 4; ++k) {
        std::printf("%s: %ld differ, worst %.0f ulps, %.3g absolute\n", names[k], differing[k],
                    worst_ulps[k], worst_error[k]);
    }
    std::printf("relief cell: %ld values, cone ratio limited by the rise %ld times\n", compared,
                limited);
    EXPECT_GT(limited, 100);  // the rise limit is exercised
    // The cell, the height and the cone ratio bit-exact: float <-> int conversions, clamps,
    // products, sums and quotients, each rounded once in both builds. Normals within the
    // tolerance above.
    for (int k = 0; k < 3; ++k) EXPECT_EQ(differing[k], 0) << names[k];
    EXPECT_EQ(failures[3], 0) << names[3];
}

// ---------------------------------------------------------------------------------------
// The rectifying projection (projection.glsl): the BTF shaders' imagePoint vs
// RectifyingProjection::apply and the tiled reduction.

struct alignas(16) ProjectionInput {
    vec4 st;  // xy s, zw t
    vec4 o;   // xy o
    vec4 p;   // xyz the volume point
};
static_assert(sizeof(ProjectionInput) == 3 * 16, "std430 array stride of the shader's Input");

const char* const kProjectionHead = R"(#include "projection.glsl"
struct Input { vec4 st; vec4 o; vec4 p; };
)";
const char* const kProjectionBody = R"(
    vec2 xy = projectToImage(p.st.xy, p.st.zw, p.o.xy, p.p.xyz);
    outputs[i] = vec4(xy, periodImagePoint(xy, p.st.xy));
)";

TEST_F(SharedGlslGl, ProjectionMatchesRectifyingProjection) {
    std::mt19937 rng(25);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), wide(-3.0f, 4.0f);
    std::vector<ProjectionInput> inputs;
    std::vector<RectifyingProjection> projections;
    for (int n = 0; n < 8192; ++n) {
        // the package's projections for every view of tiled and non-tiled surfaces, then random
        const Direction d = direction(n % kDirectionCount);
        const float depth = 0.05f + unit(rng);
        RectifyingProjection q =
            n < 4096 ? viewProjection(d.theta, d.phi, depth, n % 2 == 0) : RectifyingProjection{};
        if (n >= 4096) {
            q.sx = n % 3 == 0 ? 1.0f : 0.01f + unit(rng);
            q.sy = n % 3 == 0 ? 1.0f : 0.01f + unit(rng);
            q.tx = 24.0f * unit(rng) - 12.0f;
            q.ty = 24.0f * unit(rng) - 12.0f;
            q.ox = wide(rng);
            q.oy = wide(rng);
        }
        const vec3 point(wide(rng), wide(rng), depth * unit(rng));
        inputs.push_back(
            {vec4(q.sx, q.sy, q.tx, q.ty), vec4(q.ox, q.oy, 0.0f, 0.0f), vec4(point, 0.0f)});
        projections.push_back(q);
    }
    const std::vector<vec4> gpu =
        test::runComputeShader(*context_, "projection_test",
                               test::computeShader(kProjectionHead, kProjectionBody), inputs, 1);
    long differing = 0, reduced = 0;
    double worst_ulps = 0.0;
    for (size_t n = 0; n < inputs.size(); ++n) {
        const glm::vec2 xy = projections[n].apply(vec3(inputs[n].p));
        const glm::vec2 period = glsl::periodImagePoint(xy, {inputs[n].st.x, inputs[n].st.y});
        reduced += period != xy;
        const float cpu[4] = {xy.x, xy.y, period.x, period.y};
        for (int c = 0; c < 4; ++c) {
            if (sameBits(cpu[c], gpu[n][c])) continue;
            ++differing;
            worst_ulps = std::max(worst_ulps, ulpDistance(cpu[c], gpu[n][c]));
            if (differing <= 10) {
                ADD_FAILURE() << "input " << n << " component " << c << ": C++ " << cpu[c]
                              << " GLSL " << gpu[n][c];
            }
        }
    }
    std::printf("projection: %zu values, %ld differ, worst %.0f ulps; %ld points reduced\n",
                inputs.size() * 4, differing, worst_ulps, reduced);
    EXPECT_GT(reduced, 1000);  // the tiled reduction is exercised
    // Bit-exact: products, sums, a quotient and floor, each rounded once in both builds.
    EXPECT_EQ(differing, 0);
}

// ---------------------------------------------------------------------------------------
// The direction sets (directions.glsl): the BTF shaders' azimuth, ringDirection and
// nearestDirection vs the C++ build, which DirectionSet::nearest is, for every named set.

// The set as a GLSL constant (the runtime uploads the same values in the Btf block).
std::string ringsConstant(const DirectionSet& set) {
    const glsl::DirectionRings r = set.shaderRings();
    std::string s = "const DirectionRings kSet = DirectionRings(vec4[kMaxDirectionRings](";
    char buffer[128];
    for (int k = 0; k < kMaxDirectionRings; ++k) {
        std::snprintf(buffer, sizeof(buffer), "%svec4(%.9g, %.9g, %.9g, %.9g)", k ? ", " : "",
                      double(r.ring[k].x), double(r.ring[k].y), double(r.ring[k].z),
                      double(r.ring[k].w));
        s += buffer;
    }
    std::snprintf(buffer, sizeof(buffer), "), ivec4(%d, %d, 0, 0));\n", r.shape.x, r.shape.y);
    return s + buffer;
}

const char* const kDirectionBody = R"(
    int index = int(p.w.w);
    int ring = 0;
    while (ring + 1 < kSet.shape.x && int(kSet.ring[ring + 1].w) <= index) ++ring;
    outputs[2u * i] = vec4(float(nearestDirection(kSet, p.w.xyz)), azimuth(p.w.xyz), 0.0, 0.0);
    outputs[2u * i + 1u] =
        vec4(ringDirection(kSet, ring, index - int(kSet.ring[ring].w)), 0.0);
)";

std::vector<vec4> directionQueries(const DirectionSet& set) {
    std::mt19937 rng(26);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<vec4> inputs;
    const int count = set.count();
    for (int n = 0; n < 16384; ++n) {
        vec3 w = randomUnit(rng);
        if (n < count) w = set.direction(n).vector();               // the set itself
        if (n % 5 == 1) w *= 0.01f + 100.0f * unit(rng);            // any length
        if (n % 7 == 2) w = vec3(1e-13f * w.x, 1e-13f * w.y, w.z);  // (all but) vertical
        if (n % 11 == 3) {
            // half-way between two points of a ring in azimuth: a tie
            const int ring = 1 + n % (set.ringCount() - 1);
            const DirectionRing& r = set.rings()[size_t(ring)];
            const float phi = radians(r.phi_offset_degrees) +
                              2.0f * kPi * (float(n % r.phi_count) + 0.5f) / float(r.phi_count);
            w = sphericalDirection(radians(r.theta_degrees), phi);
        }
        inputs.emplace_back(w, float(n % count));
    }
    return inputs;
}

class DirectionsGl : public test::GlContextTest,
                     public ::testing::WithParamInterface<std::string> {};

TEST_P(DirectionsGl, MatchCpp) {
    const DirectionSet set = DirectionSet::named(GetParam());
    const glsl::DirectionRings rings = set.shaderRings();
    const std::vector<vec4> inputs = directionQueries(set);
    const std::string head =
        "#include \"directions.glsl\"\n" + ringsConstant(set) +
        "struct Input { vec4 w; };  // xyz the query, w a ring point's index\n";
    const std::vector<vec4> gpu = test::runComputeShader(
        *context_, "directions_test", test::computeShader(head.c_str(), kDirectionBody), inputs, 2);
    long index_differing = 0, index_failures = 0, azimuth_differing = 0, point_differing = 0;
    double worst_tie = 0.0, worst_azimuth = 0.0, worst_point = 0.0;
    for (size_t n = 0; n < inputs.size(); ++n) {
        const vec3 w(inputs[n]);
        const int index = int(inputs[n].w);
        int ring = 0;
        while (ring + 1 < set.ringCount() && set.ringStart(ring + 1) <= index) ++ring;
        const vec3 point = glsl::ringDirection(rings, ring, index - set.ringStart(ring));
        for (int c = 0; c < 3; ++c) {
            if (sameBits(point[c], gpu[2 * n + 1][c])) continue;
            ++point_differing;
            worst_point = std::max(worst_point, double(std::abs(point[c] - gpu[2 * n + 1][c])));
        }
        const float phi = glsl::azimuth(w);
        if (!sameBits(phi, gpu[2 * n].y)) {
            ++azimuth_differing;
            worst_azimuth = std::max(worst_azimuth, double(std::abs(phi - gpu[2 * n].y)));
        }
        const int cpu = set.nearest(w), out = int(gpu[2 * n].x);
        ASSERT_EQ(cpu, glsl::nearestDirection(rings, w));
        ASSERT_TRUE(out >= 0 && out < set.count()) << "input " << n;
        if (cpu == out) continue;
        ++index_differing;
        // Either answer of a tie: how much closer the C++ pick is, relative to |w|.
        const double tie =
            (glm::dot(w, set.direction(cpu).vector()) - glm::dot(w, set.direction(out).vector())) /
            glm::length(w);
        worst_tie = std::max(worst_tie, std::abs(tie));
        // Tolerance: llvmpipe's sin, cos and atan are not the C library's: the ring points
        // differ by about 1e-7, the azimuth by a few 1e-6 (checked below), so dot products
        // within 1e-6 of a tie may go either way.
        if (std::abs(tie) > 1e-6 && ++index_failures <= 10) {
            ADD_FAILURE() << "input " << n << " (" << w.x << ", " << w.y << ", " << w.z << "): C++ "
                          << cpu << " GLSL " << out;
        }
    }
    std::printf(
        "directions %s: %zu queries; nearestDirection differs %ld times, worst tie %.3g; "
        "azimuth differs %ld times, worst %.3g rad; ring points differ in %ld components, "
        "worst %.3g\n",
        set.name().c_str(), inputs.size(), index_differing, worst_tie, azimuth_differing,
        worst_azimuth, point_differing, worst_point);
    EXPECT_EQ(index_failures, 0);
    // GLSL 4.50 leaves the precision of sin, cos and atan undefined. The ring points: a few
    // ulps of 1 (2^-20). The azimuth: llvmpipe's atan is a polynomial good to a few 1e-6 rad,
    // 2^-17 = 7.6e-6 (an index turns on that only within the tie tolerance above).
    EXPECT_LE(worst_point, 0x1p-20);
    EXPECT_LE(worst_azimuth, 0x1p-17);
}

INSTANTIATE_TEST_SUITE_P(Sets, DirectionsGl, ::testing::ValuesIn(DirectionSet::knownNames()),
                         [](const auto& info) {
                             std::string n = info.param;
                             for (char& c : n)
                                 if (c == '-') c = '_';
                             return n;
                         });

}  // namespace
}  // namespace btf
