// Running GLSL functions on the test's GL context (a compute shader, Mesa llvmpipe in CI) to
// compare a shader file's GLSL build with its C++ build (core/lighting.h,
// core/shared_glsl.h) on the same inputs.
#pragma once

#include "runtime/gl_context.h"
#include "runtime/gl_program.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace btf::test {

// A suite sharing one headless GL context among its tests.
class GlContextTest : public testing::Test {
protected:
    static void SetUpTestSuite() { context_ = std::make_unique<GlContext>(); }
    static void TearDownTestSuite() { context_.reset(); }
    static inline std::unique_ptr<GlContext> context_;
};

// The compute shader runComputeShader runs: `head` (the #includes of the project's shader
// files by name, `struct Input` as the C++ side lays it out for std430, any other
// declarations), the buffers `inputs` (binding 0) and `outputs` (vec4, binding 1), and a main
// that runs `body` once per input with i its index and p = inputs[i].
inline std::string computeShader(const std::string& head, const std::string& body) {
    return head + R"(
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Inputs { Input inputs[]; };
layout(std430, binding = 1) writeonly buffer Outputs { vec4 outputs[]; };
uniform uint count;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= count) return;
    Input p = inputs[i];
)" + body + "}\n";
}

// One dispatch of the compute shader `source` (computeShader's) over `inputs`, with
// outputs_per_input vec4s per input: the uniform `count` is set to inputs.size() and
// ceil(count / 64) groups of 64 are run. `bind`, when given, runs after the program is in
// use (textures, uniforms). Returns the outputs; a GL error throws.
template <typename Input>
std::vector<glm::vec4> runComputeShader(GlContext& context, const std::string& name,
                                        const std::string& source, const std::vector<Input>& inputs,
                                        size_t outputs_per_input,
                                        const std::function<void(const GlProgram&)>& bind = {}) {
    const auto dir = tempDir(name);
    std::ofstream(dir / (name + ".comp")) << source;
    GlProgram program = GlProgram::compute(name + ".comp", {}, dir);

    GLuint buffers[2];
    glCreateBuffers(2, buffers);
    glNamedBufferStorage(buffers[0], GLsizeiptr(inputs.size() * sizeof(Input)), inputs.data(), 0);
    std::vector<glm::vec4> outputs(inputs.size() * outputs_per_input);
    glNamedBufferStorage(buffers[1], GLsizeiptr(outputs.size() * sizeof(glm::vec4)), nullptr, 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buffers[0]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, buffers[1]);
    program.use();
    glUniform1ui(program.uniformLocation("count"), GLuint(inputs.size()));
    if (bind) bind(program);
    glDispatchCompute(GLuint((inputs.size() + 63) / 64), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glGetNamedBufferSubData(buffers[1], 0, GLsizeiptr(outputs.size() * sizeof(glm::vec4)),
                            outputs.data());
    glDeleteBuffers(2, buffers);
    context.checkErrors("the compute shader " + name);
    return outputs;
}

}  // namespace btf::test
