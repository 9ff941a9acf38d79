// The GLSL build of shaders/lighting.glsl (a compute shader on the headless EGL context,
// Mesa llvmpipe in CI) against the C++ build (core/lighting.h) on the same inputs; and the
// shader loader's error messages.
#include "core/error.h"
#include "core/lighting.h"
#include "core/math.h"
#include "gl/gl_compute.h"
#include "runtime/gl_context.h"
#include "runtime/gl_program.h"
#include "test_util.h"

#include "random_directions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

namespace btf {
namespace {

using glm::vec3;
using glm::vec4;

// One input as the shader's std430 buffer lays it out (vec4s only: no padding rules to
// match). ts_blinn.w = shininess s, ts_cook.w = roughness m, e0.x = E0.
struct alignas(16) GpuInput {
    vec4 n, l, v, ta, td, ts_blinn, ts_cook, e0;
};
static_assert(sizeof(GpuInput) == 8 * 16, "std430 array stride of the shader's Input");

// Per input: 2 diffuse reflectances, 2 specular reflectances, shade() for 3 x 3 models.
constexpr int kOutputsPerInput = 13;

const char* const kShaderHead = R"(#include "lighting.glsl"
struct Input { vec4 n; vec4 l; vec4 v; vec4 ta; vec4 td; vec4 ts_blinn; vec4 ts_cook; vec4 e0; };
)";
const char* const kShaderBody = R"(
    vec3 n = p.n.xyz, l = p.l.xyz, v = p.v.xyz;
    uint base = i * 13u;
    outputs[base + 0u] = vec4(diffuseReflectance(DIFFUSE_LAMBERT, n, l, v, p.td), 0.0);
    outputs[base + 1u] = vec4(diffuseReflectance(DIFFUSE_OREN_NAYAR, n, l, v, p.td), 0.0);
    outputs[base + 2u] = vec4(specularReflectance(SPECULAR_BLINN_PHONG, n, l, v, p.ts_blinn), 0.0);
    outputs[base + 3u] = vec4(specularReflectance(SPECULAR_COOK_TORRANCE, n, l, v, p.ts_cook), 0.0);
    for (int d = 0; d < 3; ++d) {
        for (int s = 0; s < 3; ++s) {
            vec4 ts = s == SPECULAR_BLINN_PHONG ? p.ts_blinn : p.ts_cook;
            outputs[base + 4u + uint(3 * d + s)] =
                vec4(shade(d, s, n, l, v, p.ta.xyz, p.td, ts, p.e0.x), 0.0);
        }
    }
)";

// The same per-input outputs from the C++ build.
void evaluateCpu(const GpuInput& p, vec3* out) {
    const vec3 n(p.n), l(p.l), v(p.v);
    out[0] = glsl::diffuseReflectance(DIFFUSE_LAMBERT, n, l, v, p.td);
    out[1] = glsl::diffuseReflectance(DIFFUSE_OREN_NAYAR, n, l, v, p.td);
    out[2] = glsl::specularReflectance(SPECULAR_BLINN_PHONG, n, l, v, p.ts_blinn);
    out[3] = glsl::specularReflectance(SPECULAR_COOK_TORRANCE, n, l, v, p.ts_cook);
    for (int d = 0; d < 3; ++d) {
        for (int s = 0; s < 3; ++s) {
            const vec4 ts = s == SPECULAR_BLINN_PHONG ? p.ts_blinn : p.ts_cook;
            out[4 + 3 * d + s] = glsl::shade(d, s, n, l, v, vec3(p.ta), p.td, ts, p.e0.x);
        }
    }
}

const char* const kOutputNames[kOutputsPerInput] = {
    "lambert",   "oren-nayar", "blinn-phong", "cook-torrance", "shade 0/0",
    "shade 0/1", "shade 0/2",  "shade 1/0",   "shade 1/1",     "shade 1/2",
    "shade 2/0", "shade 2/1",  "shade 2/2"};

using test::randomUnit;

// Unit direction at polar angle theta from n, azimuth phi (Duff et al. 2017 basis).
vec3 directionAround(const vec3& n, float theta, float phi) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float c = n.x * n.y * a;
    const vec3 t(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
    const vec3 b(c, sign + n.y * n.y * a, -n.y);
    const float s = std::sin(theta);
    return glm::normalize(t * (s * std::cos(phi)) + b * (s * std::sin(phi)) + n * std::cos(theta));
}

// Random and adversarial inputs, as in tests/core/lighting_test.cpp's sweep: grazing and
// below-horizon angles, v = -l, h = n, v = l, n.h = 0, and extreme parameters.
std::vector<GpuInput> makeInputs(int count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    auto logUniform = [&](float lo, float hi) { return lo * std::pow(hi / lo, uniform(rng)); };
    auto polar = [&]() {
        switch (rng() % 6) {
            case 0:
                return 0.5f * kPi;
            case 1:
                return 0.5f * kPi - 1e-6f * uniform(rng);
            case 2:
                return 0.5f * kPi + 1e-6f * uniform(rng);
            case 3:
                return kPi * uniform(rng);
            case 4:
                return 0.0f;
            default:
                return 0.5f * kPi * uniform(rng);
        }
    };
    std::vector<GpuInput> inputs(static_cast<size_t>(count));
    for (int i = 0; i < count; ++i) {
        const vec3 n = (i % 4 == 0) ? vec3(0.0f, 0.0f, 1.0f) : randomUnit(rng);
        const vec3 l = directionAround(n, polar(), 2.0f * kPi * uniform(rng));
        vec3 v;
        switch (i % 8) {
            case 0:
                v = -l;
                break;
            case 1:
                v = glm::reflect(-l, n);
                break;
            case 2:
                v = l;
                break;
            case 3:
                v = glm::normalize(glm::dot(n, l) * n - l + 1e-7f * n);
                break;
            case 4:
                v = glm::normalize(l - 2.0f * glm::dot(n, l) * n);
                break;  // n.v = -n.l
            default:
                v = directionAround(n, polar(), 2.0f * kPi * uniform(rng));
                break;
        }
        const int p = i % 5;
        const float m = p == 0 ? 1e-4f : p == 1 ? 1.0f : logUniform(1e-4f, 1.0f);
        const float s = p == 0 ? 1e4f : p == 1 ? 1.0f : logUniform(1.0f, 1e4f);
        const float sigma = p == 0 ? 0.5f * kPi : p == 1 ? 0.0f : 0.5f * kPi * uniform(rng);
        const float f0 = p == 0 ? 1.0f : p == 1 ? 0.0f : uniform(rng);
        GpuInput& in = inputs[size_t(i)];
        in.n = vec4(n, 0.0f);
        in.l = vec4(l, 0.0f);
        in.v = vec4(v, 0.0f);
        in.ta = vec4(vec3(0.1f * uniform(rng)), 0.0f);
        in.td = vec4(uniform(rng), uniform(rng), uniform(rng), sigma);
        in.ts_blinn = vec4(uniform(rng), uniform(rng), uniform(rng), s);
        in.ts_cook = vec4(uniform(rng), uniform(rng), f0, m);
        in.e0 = vec4(p == 0 ? 1.0f : 4.0f * uniform(rng), 0.0f, 0.0f, 0.0f);
    }
    return inputs;
}

class LightingGl : public test::GlContextTest {};

std::vector<vec4> runShader(GlContext& context, const std::vector<GpuInput>& inputs) {
    return test::runComputeShader(context, "lighting_test",
                                  test::computeShader(kShaderHead, kShaderBody), inputs,
                                  kOutputsPerInput);
}

// How far the C++ result moves when n, l, v change by rounding-sized amounts: the
// largest change over kPerturbations copies whose components are scaled by 1 + u 2^-21
// (u in [-1, 1], up to 4 float ulps). GLSL may evaluate dot products in another order or
// fused (llvmpipe's differ from C++'s in the last bits, enough to flip the sign of an n.v of
// -1e-8), and its pow/exp/log2 need only be accurate to a few ulps (GLSL 4.50 section
// 4.7.1): differences of that size in n.l, n.v or n.h are what the two builds can
// disagree by, and this spread is what such a difference does to the result. It is large
// exactly where the models are ill-conditioned: at the horizon discontinuities (n.l or n.v
// changing sign), near v = -l, and in (n.h)^s for s = 1e4 or exp(-tan^2 / m^2) for
// m = 1e-4.
constexpr int kPerturbations = 24;

void perturbedSpread(const GpuInput& p, const vec3* base, vec3* spread, std::mt19937& rng) {
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    const float scale = std::ldexp(1.0f, -21);
    for (int k = 0; k < kOutputsPerInput; ++k) spread[k] = vec3(0.0f);
    for (int trial = 0; trial < kPerturbations; ++trial) {
        GpuInput q = p;
        for (vec4* w : {&q.n, &q.l, &q.v}) {
            for (int c = 0; c < 3; ++c) (*w)[c] *= 1.0f + scale * unit(rng);
        }
        vec3 out[kOutputsPerInput];
        evaluateCpu(q, out);
        for (int k = 0; k < kOutputsPerInput; ++k) {
            spread[k] = glm::max(spread[k], glm::abs(out[k] - base[k]));
        }
    }
}

TEST_F(LightingGl, GlslMatchesCpp) {
    const std::vector<GpuInput> inputs = makeInputs(4096, 11);
    const std::vector<vec4> gpu = runShader(*context_, inputs);
    std::mt19937 rng(12);
    // Tolerance per value: 1e-5 relative (the target: a few ulps through ~30 operations,
    // with exp/pow's allowed error) + twice the measured spread (the sampled maximum of
    // kPerturbations trials underestimates the true one) + 1e-20 absolute (llvmpipe flushes
    // denormal intermediates, < 1.2e-38, to 0; the largest factor applied after that,
    // D G / (pi n.v) <= 1e12 / pi, leaves them far below 1e-20).
    constexpr double kRelative = 1e-5, kAbsolute = 1e-20;
    // Reported by conditioning: values >= 1e-6 whose spread is at most kTiers[t] of them.
    const double kTiers[4] = {1e-7, 1e-6, 1e-5, 1e-3};
    long tier_count[4] = {0, 0, 0, 0}, values = 0, failures = 0;
    double tier_worst[4] = {0, 0, 0, 0}, worst_ratio = 0.0, worst_raw = 0.0;
    for (size_t i = 0; i < inputs.size(); ++i) {
        vec3 cpu[kOutputsPerInput], spread[kOutputsPerInput];
        evaluateCpu(inputs[i], cpu);
        perturbedSpread(inputs[i], cpu, spread, rng);
        for (int k = 0; k < kOutputsPerInput; ++k) {
            for (int c = 0; c < 3; ++c) {
                const double a = cpu[k][c], b = gpu[i * kOutputsPerInput + size_t(k)][c];
                ASSERT_TRUE(std::isfinite(b) && b >= 0.0) << kOutputNames[k] << " input " << i;
                const double error = std::abs(a - b);
                const double tolerance = kRelative * a + 2.0 * spread[k][c] + kAbsolute;
                worst_ratio = std::max(worst_ratio, error / tolerance);
                ++values;
                if (a > 0.0) worst_raw = std::max(worst_raw, error / a);
                for (int t = 0; t < 4; ++t) {
                    if (a >= 1e-6 && spread[k][c] <= kTiers[t] * a) {
                        ++tier_count[t];
                        tier_worst[t] = std::max(tier_worst[t], error / a);
                    }
                }
                if (error > tolerance && ++failures <= 10) {
                    ADD_FAILURE() << kOutputNames[k] << " input " << i << " channel " << c
                                  << ": C++ " << a << " GLSL " << b << " spread " << spread[k][c];
                }
            }
        }
    }
    std::printf("%s (EGL %s)\n", context_->renderer().c_str(), context_->platform().c_str());
    for (int t = 0; t < 4; ++t) {
        std::printf("values with spread <= %g relative (%ld of %ld): max relative error %.3g\n",
                    kTiers[t], tier_count[t], values, tier_worst[t]);
    }
    std::printf("all values: max relative error %.3g, max error / tolerance %.3g\n", worst_raw,
                worst_ratio);
    EXPECT_EQ(failures, 0) << "values outside their tolerance";
    // well-conditioned values (rounding-sized input changes move them by < 1e-7) meet the
    // target on their own
    EXPECT_LE(tier_worst[0], kRelative);
}

TEST_F(LightingGl, SyntaxErrorNamesFileAndLine) {
    const auto dir = test::tempDir("lighting_gl_syntax");
    std::ofstream(dir / "broken_main.comp") << "layout(local_size_x = 1) in;\n"
                                               "#include \"broken_part.glsl\"\n"
                                               "void main() { helper(); }\n";
    std::ofstream(dir / "broken_part.glsl") << "// a helper with a typo\n"
                                               "void helper() {\n"
                                               "    float x = 1.0 +;\n"
                                               "}\n";
    try {
        GlProgram::compute("broken_main.comp", {}, dir);
        FAIL() << "a shader with a syntax error compiled";
    } catch (const Error& error) {
        const std::string message = error.what();
        std::printf("message: %s\n", message.c_str());
        EXPECT_NE(message.find("broken_part.glsl:3"), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
    }
}

TEST_F(LightingGl, FragmentShaderRendersIntoFloatFramebuffer) {
    // The vertex + fragment path and the float framebuffer: a full-screen triangle whose
    // fragments write their own coordinates and the GLSL Lambert reflectance for an albedo
    // injected as a #define.
    const auto dir = test::tempDir("lighting_gl_fragment");
    std::ofstream(dir / "fullscreen.vert")
        << "void main() {\n"
           "    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);\n"
           "    gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);\n"
           "}\n";
    std::ofstream(dir / "lambert.frag")
        << "#include \"lighting.glsl\"\n"
           "layout(location = 0) out vec4 color;\n"
           "uniform vec3 light;\n"
           "void main() {\n"
           "    vec3 n = vec3(0.0, 0.0, 1.0);\n"
           "    vec3 r = diffuseReflectance(DIFFUSE_LAMBERT, n, light, n, vec4(ALBEDO));\n"
           "    color = vec4(gl_FragCoord.xy, r.x, 1.0);\n"
           "}\n";
    GlProgram program =
        GlProgram::graphics("fullscreen.vert", "lambert.frag", {"ALBEDO=0.75"}, dir);
    const int width = 7, height = 5;
    FloatFramebuffer framebuffer(width, height);
    framebuffer.bind();
    GLuint vertex_array = 0;
    glCreateVertexArrays(1, &vertex_array);
    glBindVertexArray(vertex_array);
    const vec3 light = sphericalDirection(radians(50.0f), 0.0f);
    program.use();
    glUniform3f(program.uniformLocation("light"), light.x, light.y, light.z);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    const std::vector<float> rgba = framebuffer.readRgba();
    glDeleteVertexArrays(1, &vertex_array);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    context_->checkErrors("drawing into the float framebuffer");

    const float expected =
        glsl::diffuseReflectance(DIFFUSE_LAMBERT, vec3(0, 0, 1), light, vec3(0, 0, 1), vec4(0.75f))
            .x;
    ASSERT_EQ(rgba.size(), size_t(width * height * 4));
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const float* texel = &rgba[(size_t(y) * width + x) * 4];
            // pixel centres, exact in float; row 0 of readRgba is the top row
            EXPECT_EQ(texel[0], float(x) + 0.5f);
            EXPECT_EQ(texel[1], float(height - 1 - y) + 0.5f);
            // one well-conditioned Lambert value: the 1e-5 target
            EXPECT_NEAR(texel[2], expected, 1e-5f * expected);
            EXPECT_EQ(texel[3], 1.0f);
        }
    }
}

TEST_F(LightingGl, GlErrorsBecomeErrors) {
    context_->checkErrors("nothing");  // a clean state to start from
    glEnable(0xFFFF);                  // not a capability: GL_INVALID_ENUM
    try {
        context_->checkErrors("glEnable(0xFFFF)");
        FAIL() << "an invalid enum went unnoticed";
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_EQ(message.rfind("GL error after glEnable(0xFFFF): ", 0), 0u) << message;
    }
    EXPECT_TRUE(context_->takeErrors().empty());
}

TEST(ShaderLoader, IncludesCarryLineDirectivesAndDefines) {
    const auto dir = test::tempDir("shader_loader_lines");
    std::ofstream(dir / "main.comp") << "#version 330\n// one\n#include \"part.glsl\"\nfinal\n";
    std::ofstream(dir / "part.glsl") << "part line 1\n";
    const ShaderSource source = loadShaderSource("main.comp", {"A", "B=2"}, dir);
    ASSERT_EQ(source.files.size(), 2u);
    EXPECT_EQ(source.files[0], "main.comp");
    EXPECT_EQ(source.files[1], "part.glsl");
    EXPECT_EQ(source.text,
              "#version 450 core\n#define A\n#define B 2\n#line 1 0\n\n// one\n#line 1 1\n"
              "part line 1\n#line 4 0\nfinal\n");
}

TEST(ShaderLoader, MissingIncludeNamesFileAndLine) {
    const auto dir = test::tempDir("shader_loader_missing");
    std::ofstream(dir / "main.comp") << "void f();\n  #include \"nowhere.glsl\"\n";
    try {
        loadShaderSource("main.comp", {}, dir);
        FAIL() << "a missing include was accepted";
    } catch (const Error& error) {
        EXPECT_STREQ(error.what(), "main.comp:2: cannot find include \"nowhere.glsl\"");
    }
}

TEST(ShaderLoader, IncludeCycleIsAnError) {
    const auto dir = test::tempDir("shader_loader_cycle");
    std::ofstream(dir / "a.glsl") << "#include \"b.glsl\"\n";
    std::ofstream(dir / "b.glsl") << "\n#include \"a.glsl\"\n";
    try {
        loadShaderSource("a.glsl", {}, dir);
        FAIL() << "an include cycle was accepted";
    } catch (const Error& error) {
        EXPECT_STREQ(error.what(), "b.glsl:2: #include cycle through \"a.glsl\"");
    }
}

TEST(ShaderLoader, DriverLogsAreMappedToFileNames) {
    const std::vector<std::string> files = {"main.comp", "lighting.glsl"};
    EXPECT_EQ(mapShaderLog("1:12(5): error: x\n", files), "lighting.glsl:12(5): error: x\n");
    EXPECT_EQ(mapShaderLog("0(7) : error C0000: y\n", files), "main.comp:7 : error C0000: y\n");
    EXPECT_EQ(mapShaderLog("ERROR: 1:3: z\n", files), "ERROR: lighting.glsl:3: z\n");
    // an index the table does not know stays a number
    EXPECT_EQ(mapShaderLog("5:1(1): error: w\n", files), "5:1(1): error: w\n");
}

}  // namespace
}  // namespace btf
