#include "runtime/surface_pass.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>

namespace btf {

std::string interpolationDefine(Interpolation interpolation) {
    switch (interpolation) {
        case Interpolation::Nearest:
            return "INTERP_NEAREST";
        case Interpolation::Mean:
            return "INTERP_MEAN";
        case Interpolation::Full:
            return "INTERP_FULL";
        case Interpolation::Fit:
            return "INTERP_FIT";
    }
    throw Error("interpolationDefine: unknown interpolation");
}

FrameUniforms frameUniforms(const PackageTextures& textures, const Camera& camera,
                            const RenderSettings& s) {
    const PackageInfo& info = textures.info();
    if (s.cone_steps < 1 || s.binary_steps < 0 || s.shadow_steps < 1)
        throw Error("render settings: cone steps and shadow steps must be >= 1, binary steps >= 0");
    if (s.repeat < 1) throw Error("render settings: repeat must be >= 1");
    const float light_length = glm::length(s.light);
    if (!std::isfinite(light_length) || std::abs(light_length - 1.0f) > 1e-3f)
        throw Error("render settings: the light direction must be a unit vector");
    if (s.lod && !std::isfinite(*s.lod)) throw Error("render settings: lod must be finite");
    FrameUniforms f{};
    f.view_proj = camera.view_proj;
    f.inv_view_proj = camera.inv_view_proj;
    f.eye = glm::vec4(camera.eye, camera.perspective ? 1.0f : 0.0f);
    const float e0 = s.light_intensity >= 0.0f ? s.light_intensity : info.light_intensity;
    f.light = glm::vec4(glm::normalize(s.light), s.directional ? std::max(e0, 0.0f) : 0.0f);
    // A tiled surface in the rectified framing is unbounded, as the synthesizer traces it;
    // otherwise a patch of `repeat` tiles; a non-tiled one is its unit block.
    const float side = info.tiled ? (camera.rectified ? 0.0f : float(s.repeat)) : 1.0f;
    f.volume =
        glm::vec4(std::max(info.depth, 0.0f), side, textures.minHeight(), textures.maxHeight());
    // lod = log2(distance * R * footprint) for perspective cameras, log2(R * footprint) for
    // orthographic ones (relief_common.glsl fragmentLod).
    const float r = float(std::max(info.resolution, 1));
    f.lod_params = camera.perspective
                       ? glm::vec4(r * camera.pixel_footprint, 0.0f, s.lod_bias, 0.0f)
                       : glm::vec4(0.0f, r * camera.pixel_footprint, s.lod_bias, 0.0f);
    int flags = 0;
    if (info.tiled) flags |= kFlagTiled;
    if (s.shadows && info.shadows) flags |= kFlagShadows;
    // Nothing above the horizon can be occluded on a flat field (synth/trace.cpp skips it too).
    if (textures.minHeight() == textures.maxHeight() || info.depth <= 0.0f) flags |= kFlagFlat;
    if (s.lod) {
        flags |= kFlagForcedLod;
        f.lod_params.w = *s.lod;
    }
    if (s.show_lod) flags |= kFlagShowLod;
    if (s.weight_filter == WeightFilter::Linear) flags |= kFlagLinearWeights;
    if (s.texture_filter == TextureFilter::Mipmap) flags |= kFlagMipmap;
    // The enums are numbered as the shaders number the models (core/modes.h).
    f.models =
        glm::ivec4(int(info.diffuse_model), int(info.specular_model), flags, info.resolution);
    f.steps = glm::ivec4(s.cone_steps, s.binary_steps, s.shadow_steps, 0);
    f.viewport = glm::ivec4(camera.width, camera.height, 0, 0);
    for (int c = 0; c < 3; ++c)
        f.components[c] = s.components[size_t(c)] < 0
                              ? info.components[size_t(c)]
                              : std::min(s.components[size_t(c)], info.components[size_t(c)]);
    return f;
}

SurfacePass::SurfacePass() {
    glCreateVertexArrays(1, &vao_);
    glCreateBuffers(1, &frame_buffer_);
    glNamedBufferStorage(frame_buffer_, sizeof(FrameUniforms), nullptr, GL_DYNAMIC_STORAGE_BIT);
}

SurfacePass::~SurfacePass() {
    programs_.clear();
    glDeleteBuffers(1, &frame_buffer_);
    glDeleteVertexArrays(1, &vao_);
}

const GlProgram& SurfacePass::program(const std::string& fragment,
                                      const std::vector<std::string>& defines) {
    std::string key = fragment;
    for (const std::string& d : defines) key += "|" + d;
    auto it = programs_.find(key);
    if (it == programs_.end()) {
        std::vector<std::string> all = textureUnitDefines();
        all.insert(all.end(), defines.begin(), defines.end());
        it = programs_.emplace(key, GlProgram::graphics("relief.vert", fragment, all)).first;
    }
    return it->second;
}

void SurfacePass::draw(const GlProgram& program, const PackageTextures& textures,
                       const FrameUniforms& frame) {
    glNamedBufferSubData(frame_buffer_, 0, sizeof(FrameUniforms), &frame);
    glBindBufferBase(GL_UNIFORM_BUFFER, kFrameBlockBinding, frame_buffer_);
    textures.bind();
    program.use();
    glViewport(0, 0, frame.viewport.x, frame.viewport.y);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
}

}  // namespace btf
