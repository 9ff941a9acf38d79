#include "synth/color.h"

#include "core/ycbcr.h"

namespace btf {

void rgbToYCbCrPlane(const float* rgb, size_t count, int channel, float* plane) {
    for (size_t i = 0; i < count; ++i) {
        const glm::vec3 ycc = rgbToYCbCr(glm::vec3(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
        plane[i] = ycc[channel];
    }
}

void rgbToYCbCr(const float* rgb, size_t count, float* ycc) {
    for (size_t i = 0; i < count; ++i) {
        const glm::vec3 v = rgbToYCbCr(glm::vec3(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
        ycc[3 * i] = v.x;
        ycc[3 * i + 1] = v.y;
        ycc[3 * i + 2] = v.z;
    }
}

void ycbcrToRgb(const float* ycc, size_t count, float* rgb) {
    for (size_t i = 0; i < count; ++i) {
        const glm::vec3 v = ycbcrToRgb(glm::vec3(ycc[3 * i], ycc[3 * i + 1], ycc[3 * i + 2]));
        rgb[3 * i] = v.x;
        rgb[3 * i + 1] = v.y;
        rgb[3 * i + 2] = v.z;
    }
}

}  // namespace btf
