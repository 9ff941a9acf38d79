// Bilinear sampling of a scene texture on the height-sample grid (core/scene.h, Texture): the
// shaders' own sampling (shaders/grid.glsl), so the synthesizer and the renderer agree.
#include "core/scene.h"

#include "core/shared_glsl.h"

namespace btf {

glm::vec4 Texture::rgba(const float* t, int channels) {
    switch (channels) {
        case 1:
            return {t[0], t[0], t[0], 0.0f};
        case 2:
            return {t[0], t[0], t[0], t[1]};
        case 3:
            return {t[0], t[1], t[2], 0.0f};
        default:
            return {t[0], t[1], t[2], t[3]};
    }
}

glm::vec4 Texture::rgbaAt(float u, float v, bool tiled) const {
    float texel[16];
    sample(u, v, tiled, texel);
    return rgba(texel, image.channels);
}

void Texture::sample(float u, float v, bool tiled, float* out) const {
    // precondition violated: nothing to sample, out untouched (a GL texture is never empty)
    if (image.empty()) return;
    glm::ivec2 i0, i1;
    glm::vec2 f;
    glsl::gridCell(glm::vec2(u, v), glm::ivec2(image.width, image.height), tiled, i0, i1, f);
    const float* t00 = image.texel(i0.x, i0.y);
    const float* t10 = image.texel(i1.x, i0.y);
    const float* t01 = image.texel(i0.x, i1.y);
    const float* t11 = image.texel(i1.x, i1.y);
    for (int k = 0; k < image.channels; ++k)
        out[k] = glsl::gridBlend(t00[k], t10[k], t01[k], t11[k], f);
}

}  // namespace btf
