#include "runtime/relief_renderer.h"

#include "runtime/environment.h"

namespace btf {

ReliefRenderer::ReliefRenderer(const PackageTextures& textures) : textures_(textures) {
    pass_.program("relief.frag", {});  // compile now: errors surface at construction
}

void ReliefRenderer::draw(const Camera& camera, const RenderSettings& settings) {
    const FrameUniforms frame = frameUniforms(textures_, camera, settings);
    const std::vector<std::string> defines =
        settings.environment ? environmentDefines() : std::vector<std::string>{};
    pass_.draw(pass_.program("relief.frag", defines), textures_, frame);
}

}  // namespace btf
