// The raw BTF: 81 x 81 rectified R x R images in linear RGB, with a coverage mask per view.
#pragma once

#include "core/directions.h"

#include <vector>

namespace btf {

struct RawBtf {
    int resolution = 0;  // R: image side in pixels

    // rgb[(((view * 81 + light) * R + y) * R + x) * 3 + c]; row y = 0 is the top (v = 1) row.
    std::vector<float> rgb;
    // mask[(view * R + y) * R + x]: fraction of the pixel's samples that hit the surface, in
    // [0, 1]; 0 = empty. Coverage depends on the view only, not on the light.
    std::vector<float> mask;

    RawBtf() = default;
    explicit RawBtf(int r)
        : resolution(r),
          rgb(size_t(kDirectionCount) * kDirectionCount * r * r * 3, 0.0f),
          mask(size_t(kDirectionCount) * r * r, 0.0f) {}

    size_t pixelCount() const { return size_t(resolution) * resolution; }
    float* image(int view, int light) {
        return &rgb[(size_t(view) * kDirectionCount + light) * pixelCount() * 3];
    }
    const float* image(int view, int light) const {
        return &rgb[(size_t(view) * kDirectionCount + light) * pixelCount() * 3];
    }
    float* viewMask(int view) { return &mask[size_t(view) * pixelCount()]; }
    const float* viewMask(int view) const { return &mask[size_t(view) * pixelCount()]; }
};

}  // namespace btf
