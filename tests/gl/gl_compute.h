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

// One dispatch of the compute shader `source` (its text, which #includes the project's
// shader files by name) over `inputs`: they are bound as the std430 buffer at binding 0, a
// buffer of outputs_per_input vec4s per input at binding 1, the uniform uint `count` is set
// to inputs.size(), and ceil(count / 64) groups are run (the shader declares
// local_size_x = 64). `bind`, when given, runs after the program is in use (textures,
// uniforms). Returns the outputs; a GL error throws.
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
