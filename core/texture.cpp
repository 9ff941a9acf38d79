// Bilinear sampling of a scene texture on the height-sample grid (core/scene.h, Texture).
#include "core/scene.h"

#include <algorithm>
#include <cmath>

namespace btf {

void Texture::sample(float u, float v, bool tiled, float* out) const {
    const int w = image.width, h = image.height, c = image.channels;
    if (image.empty()) return;  // precondition violated: nothing to sample, out untouched
    // NaN coordinates would turn into out-of-range indices below; clamp them to the corner.
    if (!std::isfinite(u)) u = 0.0f;
    if (!std::isfinite(v)) v = 0.0f;
    int x0, x1, y0, y1;
    float fx, fy;
    if (tiled) {
        // Texel i sits at u = i / W: x = u W, wrapped into [0, W).
        const float x = (u - std::floor(u)) * float(w);
        const float y = ((1.0f - v) - std::floor(1.0f - v)) * float(h);
        x0 = std::min(int(x), w - 1);
        y0 = std::min(int(y), h - 1);
        fx = x - float(x0);
        fy = y - float(y0);
        x1 = (x0 + 1) % w;
        y1 = (y0 + 1) % h;
    } else {
        // Texel i sits at u = i / (W - 1); clamp to the border texels.
        const float x = std::clamp(u, 0.0f, 1.0f) * float(std::max(w - 1, 0));
        const float y = (1.0f - std::clamp(v, 0.0f, 1.0f)) * float(std::max(h - 1, 0));
        x0 = std::min(int(x), std::max(w - 2, 0));
        y0 = std::min(int(y), std::max(h - 2, 0));
        fx = std::min(x - float(x0), 1.0f);
        fy = std::min(y - float(y0), 1.0f);
        x1 = std::min(x0 + 1, w - 1);
        y1 = std::min(y0 + 1, h - 1);
    }
    const float* t00 = image.texel(x0, y0);
    const float* t10 = image.texel(x1, y0);
    const float* t01 = image.texel(x0, y1);
    const float* t11 = image.texel(x1, y1);
    for (int k = 0; k < c; ++k) {
        const float top = t00[k] + fx * (t10[k] - t00[k]);
        const float bottom = t01[k] + fx * (t11[k] - t01[k]);
        out[k] = top + fy * (bottom - top);
    }
}

}  // namespace btf
