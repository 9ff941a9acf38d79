// The raw BTF: n x n rectified R x R images (n views x n lights of its direction set) in
// linear RGB, with a coverage mask per view.
#pragma once

#include "core/directions.h"
#include "synth/huge_pages.h"

#include <utility>
#include <vector>

namespace btf {

struct RawBtf {
    int resolution = 0;       // R: image side in pixels
    DirectionSet directions;  // the views' and lights' set; n = directions.count()

    // rgb[(((view * n + light) * R + y) * R + x) * 3 + c]; row y = 0 is the top (v = 1) row.
    std::vector<float> rgb;
    // mask[(view * R + y) * R + x]: fraction of the pixel's samples that hit the surface, in
    // [0, 1]; 0 = empty. Coverage depends on the view only, not on the light.
    std::vector<float> mask;

    RawBtf() = default;
    // All zeros, in huge pages where the system gives them (synth/huge_pages.h).
    explicit RawBtf(int r, DirectionSet set = DirectionSet::thesis())
        : resolution(r), directions(std::move(set)) {
        const size_t n = size_t(directions.count()), pixels = size_t(r) * size_t(r);
        resizeWithHugePages(rgb, n * n * pixels * 3);
        resizeWithHugePages(mask, n * pixels);
    }

    int count() const { return directions.count(); }  // n
    size_t pixelCount() const { return size_t(resolution) * resolution; }
    float* image(int view, int light) {
        return &rgb[(size_t(view) * size_t(count()) + size_t(light)) * pixelCount() * 3];
    }
    const float* image(int view, int light) const {
        return &rgb[(size_t(view) * size_t(count()) + size_t(light)) * pixelCount() * 3];
    }
    float* viewMask(int view) { return &mask[size_t(view) * pixelCount()]; }
    const float* viewMask(int view) const { return &mask[size_t(view) * pixelCount()]; }
};

}  // namespace btf
