#include "runtime/btf_renderer.h"

#include "core/error.h"
#include "runtime/environment.h"

#include <string>

namespace btf {

BtfUniforms btfUniforms(const PackageTextures& textures, const char* who) {
    const PackageLayout& layout = textures.layout();
    if (layout.levels() > kMaxBtfLevels)
        throw Error(std::string(who) + ": " + std::to_string(layout.levels()) +
                    " pyramid levels, at most " + std::to_string(kMaxBtfLevels) + " supported");
    BtfUniforms u{};
    u.shape = glm::ivec4(layout.levels(), layout.groups, textures.info().resolution, 0);
    for (int c = 0; c < 3; ++c) {
        u.first_group[c] = layout.first_group[c];
        u.group_count[c] = layout.group_count[c];
    }
    for (int k = 0; k < layout.levels(); ++k) {
        const glm::ivec2 origin = layout.weightTileOrigin(k, 0);
        u.level_tile[k] = glm::ivec4(origin, layout.level_sizes[k], 0);
    }
    u.directions = textures.info().directionSet().shaderRings();
    return u;
}

BtfRenderer::BtfRenderer(const PackageTextures& textures) : textures_(textures) {
    if (!textures.hasBtf()) throw Error("BTF renderer: the package has no BTF parts");
    const BtfUniforms u = btfUniforms(textures, "BTF renderer");
    glCreateBuffers(1, &btf_buffer_);
    glNamedBufferStorage(btf_buffer_, sizeof(BtfUniforms), &u, 0);
}

BtfRenderer::~BtfRenderer() {
    glDeleteBuffers(1, &btf_buffer_);
}

void BtfRenderer::draw(const Camera& camera, const RenderSettings& settings) {
    if (settings.mode == RenderMode::Relief)
        throw Error("BTF renderer: relief mode is the relief renderer's");
    std::vector<std::string> defines = {interpolationDefine(settings.interpolation)};
    if (settings.mode == RenderMode::Mixed) defines.push_back("MIXED");
    if (settings.environment)
        for (const std::string& d : environmentDefines()) defines.push_back(d);
    const GlProgram& program = pass_.program("btf.frag", defines);
    const FrameUniforms frame = frameUniforms(textures_, camera, settings);
    glBindBufferBase(GL_UNIFORM_BUFFER, kBtfBlockBinding, btf_buffer_);
    pass_.draw(program, textures_, frame);
}

}  // namespace btf
