#include "synth/pyramid.h"

#include "core/package.h"

#include <algorithm>
#include <cstring>

namespace btf {
namespace {

// One step of the box filter from a level of side `s` to side `t` = ceil(s / 2). With
// `weight` (the coverage of the fine level) each child counts by its coverage; a parent with
// no covered child is 0. Without, children count equally (unmasked filter). Float sums of
// four values: the reconstruction reads the same G values, so rounding here cannot make it
// inexact.
void boxDown(const float* fine, const float* weight, int s, float* coarse, int t) {
    for (int y = 0; y < t; ++y) {
        const int y0 = 2 * y, y1 = std::min(2 * y + 1, s - 1);
        const float* f0 = fine + size_t(y0) * s;
        const float* f1 = fine + size_t(y1) * s;
        // A missing row or column at an odd border is the same pixel again with weight 0.
        const float row_weight = y1 == y0 ? 0.0f : 1.0f;
        for (int x = 0; x < t; ++x) {
            const int x0 = 2 * x, x1 = std::min(2 * x + 1, s - 1);
            const float col_weight = x1 == x0 ? 0.0f : 1.0f;
            float w00 = 1.0f, w01 = col_weight, w10 = row_weight, w11 = row_weight * col_weight;
            if (weight) {
                const float* m0 = weight + size_t(y0) * s;
                const float* m1 = weight + size_t(y1) * s;
                w00 *= m0[x0];
                w01 *= m0[x1];
                w10 *= m1[x0];
                w11 *= m1[x1];
            }
            const float sum = w00 * f0[x0] + w01 * f0[x1] + w10 * f1[x0] + w11 * f1[x1];
            const float weight_sum = (w00 + w01) + (w10 + w11);
            // An empty block has no colour of its own; 0 keeps it finite (its pixels are
            // filled by the border mode and never read as data).
            coarse[size_t(y) * t + x] = weight_sum > 0.0f ? sum / weight_sum : 0.0f;
        }
    }
}

}  // namespace

PyramidShape pyramidShape(int resolution) {
    PyramidShape shape;
    shape.sizes = pyramidLevelSizes(resolution);
    for (int s : shape.sizes) {
        shape.offsets.push_back(shape.total);
        shape.total += size_t(s) * s;
    }
    return shape;
}

void buildCoveragePyramid(const PyramidShape& shape, const float* mask, float* out) {
    std::memcpy(out, mask, shape.pixels(0) * sizeof(float));
    for (int k = 0; k + 1 < shape.levels(); ++k) {
        // Unweighted mean of the children: the fraction of the parent's area that is covered.
        boxDown(out + shape.offset(k), nullptr, shape.sizes[k], out + shape.offset(k + 1),
                shape.sizes[k + 1]);
    }
}

void buildFilterPyramid(const PyramidShape& shape, const float* image, const float* coverage,
                        BorderMode border, float* out, float* scratch, int last_level,
                        int first_level) {
    const int levels = shape.levels();
    const bool masked = border != BorderMode::None;
    if (last_level < 0 || last_level >= levels) last_level = levels - 1;
    // Gaussian levels G_0 .. G_{last + 1} into scratch.
    const int gaussians = std::min(last_level + 2, levels);
    std::memcpy(scratch, image, shape.pixels(0) * sizeof(float));
    for (int k = 0; k + 1 < gaussians; ++k)
        boxDown(scratch + shape.offset(k), masked ? coverage + shape.offset(k) : nullptr,
                shape.sizes[k], scratch + shape.offset(k + 1), shape.sizes[k + 1]);

    for (int k = std::max(first_level, 0); k <= last_level; ++k) {
        const int s = shape.sizes[k];
        const float* g = scratch + shape.offset(k);
        const float* m = masked ? coverage + shape.offset(k) : nullptr;
        float* f = out + shape.offset(k);
        const bool gaussian = k + 1 == levels;
        const float* g_up = gaussian ? nullptr : scratch + shape.offset(k + 1);
        const int t = gaussian ? 0 : shape.sizes[k + 1];
        for (int y = 0; y < s; ++y) {
            const float* up = gaussian ? nullptr : g_up + size_t(y / 2) * t;
            float* row = f + size_t(y) * s;
            const float* g_row = g + size_t(y) * s;
            if (gaussian)
                std::copy_n(g_row, s, row);
            else
                for (int x = 0; x < s; ++x) row[x] = g_row[x] - up[x / 2];  // L_k = G_k - up(G_k+1)
        }
        if (!masked) continue;
        double covered_sum = 0.0, covered_weight = 0.0;
        for (size_t i = 0; i < shape.pixels(k); ++i)
            if (m[i] > 0.0f) {
                covered_sum += double(m[i]) * f[i];
                covered_weight += m[i];
            }
        float fill = 0.0f;  // Black, and Average of an image with nothing covered
        if (border != BorderMode::Black && covered_weight > 0.0)
            fill = float(covered_sum / covered_weight);
        for (size_t i = 0; i < shape.pixels(k); ++i)
            if (!(m[i] > 0.0f)) f[i] = fill;
    }
}

void reconstructPyramidLevel(const PyramidShape& shape, const float* levels, int level, float* out,
                             float* scratch) {
    const int last = shape.levels() - 1;
    // Start from the Gaussian level and add one Laplacian level at a time, upsampling by
    // nearest neighbour; out and scratch alternate so each step reads the coarser result.
    float* bufs[2] = {out, scratch};
    // Choose the starting buffer so that the finest step lands in `out`.
    int cur = (last - level) % 2 == 0 ? 0 : 1;
    std::memcpy(bufs[cur], levels + shape.offset(last), shape.pixels(last) * sizeof(float));
    for (int k = last - 1; k >= level; --k) {
        const int s = shape.sizes[k], t = shape.sizes[k + 1];
        const float* coarse = bufs[cur];
        float* fine = bufs[1 - cur];
        const float* lap = levels + shape.offset(k);
        for (int y = 0; y < s; ++y)
            for (int x = 0; x < s; ++x)
                fine[size_t(y) * s + x] =
                    coarse[size_t(y / 2) * t + x / 2] + lap[size_t(y) * s + x];
        cur = 1 - cur;
    }
}

}  // namespace btf
