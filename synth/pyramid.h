// Mask-aware filter pyramids of BTF images (thesis 3.3.1) with border filling (thesis 3.4,
// fig. 5.3), after Ma et al. 2005, "Level-of-detail representation of bidirectional texture
// functions for real-time rendering".
//
// One image channel (R x R floats) and its coverage (fractions in [0, 1], 0 = empty) become
// a filter pyramid F_0 .. F_{L-1}: Laplacian levels F_k = G_k - up(G_{k+1}) and the Gaussian
// level F_{L-1} = G_{L-1}, with level sizes pyramidLevelSizes(R) (core/package.h).
//   - G_{k+1} = box filter of G_k over each 2 x 2 block (fewer children at an odd border),
//     weighting each child by its coverage, so only covered pixels count; a block with no
//     coverage stays empty. Coverage of a parent = mean coverage of its children.
//   - up() is nearest-neighbour: pixel (x, y) of level k reads (x / 2, y / 2) of level k + 1.
//   - Reconstruction G_k = up(G_{k+1}) + F_k is exact on covered pixels (up to float
//     rounding), whatever the border filling wrote into empty ones.
// Border modes (btf.border):
//   none     the thesis's "NoBorder": empty pixels are black and the filter is unmasked;
//   black    masked filter, empty pixels of every level set to 0;
//   average  masked filter, empty pixels of every level set to the coverage-weighted mean of
//            that level's covered pixels (about 0 on Laplacian levels, the mean colour on the
//            Gaussian level);
//   impute   as average here; the PCA stage then re-estimates the empty pixels
//            (synth/compress.cpp, thesis 3.4 "Multiple PCA passes").
// Tiled surfaces: their images are one period of the surface (core/projection.h
// tiledProjection), and the blocks of an even side never straddle the image border, so a
// level whose side times 2^k is R (every level of a power-of-two R, e.g. 64, 32, .., 4) is
// exactly the box filter of the periodic image and periodic itself; no wrapping is needed.
// From the first odd side on, the last block of a row or column is narrower (a wrapped
// block would count column 0 twice), so such levels are periodic only up to that texel;
// the runtime wraps its lookups only on the exact levels (shaders/btf_common.glsl).
// Buffers hold all levels one after the other: level k at offset(k), s_k x s_k row-major,
// row 0 the top row, as the raw BTF's images.
#pragma once

#include "core/scene.h"

#include <cstddef>
#include <vector>

namespace btf {

struct PyramidShape {
    std::vector<int> sizes;       // s_k
    std::vector<size_t> offsets;  // start of level k in a concatenated buffer
    size_t total = 0;             // sum of s_k^2

    int levels() const { return int(sizes.size()); }
    size_t pixels(int level) const { return size_t(sizes[level]) * sizes[level]; }
    size_t offset(int level) const { return offsets[level]; }
};

// Shape for image side resolution >= 1.
PyramidShape pyramidShape(int resolution);

// Coverage of every level from the level-0 mask (R x R): out has shape.total values.
void buildCoveragePyramid(const PyramidShape& shape, const float* mask, float* out);

// The filter pyramid of one channel image (R x R) into out (shape.total values).
// `coverage` is the image's coverage pyramid (buildCoveragePyramid); border None ignores it
// (unmasked filter, no empty pixels); Impute fills like Average. `scratch` holds shape.total
// floats (the Gaussian levels). Only levels first_level .. last_level are written (-1: all),
// and only the Gaussian levels those need are computed; a level's values do not depend on
// which others are written.
void buildFilterPyramid(const PyramidShape& shape, const float* image, const float* coverage,
                        BorderMode border, float* out, float* scratch, int last_level = -1,
                        int first_level = 0);

// Gaussian level `level` reconstructed from filter levels level .. L-1 of `levels`
// (shape.total values): writes s_level^2 values to out. `scratch` holds s_level^2 floats.
void reconstructPyramidLevel(const PyramidShape& shape, const float* levels, int level, float* out,
                             float* scratch);

}  // namespace btf
