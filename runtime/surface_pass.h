// The draw call every surface renderer shares: one full-viewport triangle whose fragments cast
// rays into the surface volume (shaders/relief.vert), the per-frame uniform block of
// shaders/relief_common.glsl, and a cache of programs compiled with different #defines.
#pragma once

#include "core/shared_glsl.h"
#include "runtime/camera.h"
#include "runtime/gl_program.h"
#include "runtime/render_settings.h"
#include "runtime/textures.h"

#include <glad/gl.h>
#include <glm/glm.hpp>

#include <map>
#include <string>
#include <vector>

namespace btf {

// Flags of FrameUniforms::models.z: the shaders' own constants (shaders/shared_constants.glsl).
using glsl::kFlagFlat;
using glsl::kFlagForcedLod;
using glsl::kFlagLinearWeights;
using glsl::kFlagMipmap;
using glsl::kFlagShadows;
using glsl::kFlagShowLod;
using glsl::kFlagTiled;

// Uniform block `Frame` (binding kFrameBlockBinding) of shaders/relief_common.glsl, std140.
struct alignas(16) FrameUniforms {
    glm::mat4 view_proj;
    glm::mat4 inv_view_proj;
    glm::vec4 eye;          // xyz eye, w = 1 perspective / 0 orthographic
    glm::vec4 light;        // xyz toward the light, w = E0
    glm::vec4 volume;       // depth, patch side (0 = unbounded), min and max height
    glm::vec4 lod_params;   // distance scale, constant, bias, forced lod
    glm::ivec4 models;      // diffuse model, specular model, flags, BTF resolution
    glm::ivec4 steps;       // cone steps, binary steps, shadow cone steps, 0
    glm::ivec4 viewport;    // width, height, 0, 0
    glm::ivec4 components;  // components summed per channel (Y, Cb, Cr), 0
};
static_assert(sizeof(FrameUniforms) == 2 * 64 + 8 * 16, "std140 layout of the Frame block");

// Uniform-block bindings of the Frame and Btf blocks (shaders/shared_constants.glsl).
using glsl::kBtfBlockBinding;
using glsl::kFrameBlockBinding;

// The shaders' define for an interpolation: INTERP_NEAREST, INTERP_MEAN, INTERP_FULL or
// INTERP_FIT (btf_common.glsl).
std::string interpolationDefine(Interpolation interpolation);

// The frame block for a package, camera and settings. Throws Error for settings out of range
// (steps < 1, repeat < 1, a non-unit or non-finite light).
FrameUniforms frameUniforms(const PackageTextures& textures, const Camera& camera,
                            const RenderSettings& settings);

// A renderer's GL objects. Requires a current GL 4.5 context for its whole life.
class SurfacePass {
public:
    SurfacePass();
    ~SurfacePass();
    SurfacePass(const SurfacePass&) = delete;
    SurfacePass& operator=(const SurfacePass&) = delete;

    // The program for fragment shader `fragment` (with relief.vert) and `defines` (the texture
    // units are added), compiled on first use.
    const GlProgram& program(const std::string& fragment, const std::vector<std::string>& defines);

    // Uploads `frame`, binds the textures and draws the full-viewport triangle with `program`
    // into the bound framebuffer (viewport = camera size; depth test on, LESS).
    void draw(const GlProgram& program, const PackageTextures& textures,
              const FrameUniforms& frame);

private:
    GLuint vao_ = 0;
    GLuint frame_buffer_ = 0;  // uniform buffer of FrameUniforms
    std::map<std::string, GlProgram> programs_;
};

}  // namespace btf
