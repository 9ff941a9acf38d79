#include "runtime/relief_renderer.h"

namespace btf {

ReliefRenderer::ReliefRenderer(const PackageTextures& textures) : textures_(textures) {
    pass_.program("relief.frag", {});  // compile now: errors surface at construction
}

void ReliefRenderer::draw(const Camera& camera, const RenderSettings& settings) {
    const FrameUniforms frame = frameUniforms(textures_, camera, settings);
    pass_.draw(pass_.program("relief.frag", {}), textures_, frame);
}

}  // namespace btf
