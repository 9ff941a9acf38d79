#include "synth/color.h"

#include "core/ycbcr.h"

namespace btf {

void rgbToYCbCrPlane(const float* rgb, size_t count, int channel, float* plane) {
    for (size_t i = 0; i < count; ++i) {
        const glm::vec3 ycc = rgbToYCbCr(glm::vec3(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
        plane[i] = ycc[channel];
    }
}

void rgbToYCbCrPlanes(const float* rgb, size_t count, float* planes) {
    for (size_t i = 0; i < count; ++i) {
        const glm::vec3 ycc = rgbToYCbCr(glm::vec3(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
        for (int c = 0; c < 3; ++c) planes[size_t(c) * count + i] = ycc[c];
    }
}

namespace {

// out[3 i .. 3 i + 2] = f(in[3 i .. 3 i + 2]).
template <typename F>
void mapTriples(const float* in, size_t count, float* out, F f) {
    for (size_t i = 0; i < count; ++i) {
        const glm::vec3 v = f(glm::vec3(in[3 * i], in[3 * i + 1], in[3 * i + 2]));
        out[3 * i] = v.x;
        out[3 * i + 1] = v.y;
        out[3 * i + 2] = v.z;
    }
}

}  // namespace

void rgbToYCbCr(const float* rgb, size_t count, float* ycc) {
    mapTriples(rgb, count, ycc, [](const glm::vec3& v) { return rgbToYCbCr(v); });
}

void ycbcrToRgb(const float* ycc, size_t count, float* rgb) {
    mapTriples(ycc, count, rgb, [](const glm::vec3& v) { return ycbcrToRgb(v); });
}

}  // namespace btf
