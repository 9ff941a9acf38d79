// Internals of the relief map shared by its construction (core/relief_map.cpp) and the relaxed
// cone ratio algorithms (core/relief_cones.cpp): the height samples as a grid in texel units,
// the surface triangulation (README, "Surface") on it, and the cone ratio entry points. Not
// for other modules: they use core/relief_map.h.
#pragma once

#include "core/relief_map.h"
#include "core/shared_glsl.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace btf::relief {

// Height samples addressed by column i (from u = 0) and row k (from v = 0), in texel units.
struct Grid {
    int w = 0;
    int h = 0;
    bool tiled = false;
    const float* data = nullptr;  // image rows, row j = rowOf(k)
    size_t stride = 1;            // floats per texel in `data`

    // Image row of grid row k (0 <= k < h): the sample at v = k / (h - 1) sits in row
    // h - 1 - k; tiled, v = 1 - j / h puts v = k / h in row (h - k) mod h (row 0 at v = 1,
    // which is v = 0).
    int rowOf(int k) const { return glsl::reliefRow(k, h, tiled); }
    float at(int i, int k) const { return data[(size_t(rowOf(k)) * w + i) * stride]; }
    // Wrapped (tiled) or clamped (non-tiled) sample.
    float atAny(int i, int k) const {
        if (tiled) {
            i %= w;
            k %= h;
            return at(i < 0 ? i + w : i, k < 0 ? k + h : k);
        }
        return at(std::clamp(i, 0, w - 1), std::clamp(k, 0, h - 1));
    }
};

// The cell holding continuous texel coordinates (x, y) and the local coordinates in it.
struct Cell {
    int i0, i1, k0, k1;
    float fu, fv;
};

// The relief shader's (relief_cell.glsl): x in texel units along an axis of n samples.
using glsl::locateAxis;

inline Cell locate(const Grid& g, float x, float y) {
    Cell c{};
    locateAxis(x, g.w, g.tiled, c.i0, c.i1, c.fu);
    locateAxis(y, g.h, g.tiled, c.k0, c.k1, c.fv);
    return c;
}

// The surface triangulation of the README's "Surface" section (relief_cell.glsl).
using glsl::triangulated;

inline float heightTexel(const Grid& g, float x, float y) {
    const Cell c = locate(g, x, y);
    return triangulated(g.at(c.i0, c.k0), g.at(c.i1, c.k0), g.at(c.i0, c.k1), g.at(c.i1, c.k1),
                        c.fu, c.fv);
}

inline Grid heightGrid(const Image& image, bool tiled) {
    return Grid{image.width, image.height, tiled, image.data.data(), size_t(image.channels)};
}

// Cone ratio of every sample of `g` (index k * w + i), by thesis algorithm 1 or 2,
// multithreaded; algorithm 2 pruned, with the same result as plainConeRatio.
std::vector<float> coneRatios(const Grid& g, ConeAlgorithm algorithm);

// Cone ratio of sample (i, k) by the plain algorithm (no pruning).
float plainConeRatio(const Grid& g, ConeAlgorithm algorithm, int i, int k);

}  // namespace btf::relief
