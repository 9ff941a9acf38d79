// The PCA data matrices of the filtered BTF (thesis 3.3.2): for pyramid level k and channel
// c, a P_k x n^2 matrix (P_k = s_k^2 pixels, n the raw BTF's direction count, 6561 for the
// default set) whose column j = view * n + light is level k
// of image j's filter pyramid in channel c (synth/pyramid.h), so row p is pixel p's ABRDF.
// Built straight from the raw RGB, image by image in parallel, without a converted copy of
// the whole BTF.
#pragma once

#include "core/scene.h"
#include "synth/pyramid.h"
#include "synth/raw_btf.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace btf {

// ABRDF entries of the default set (6561); a raw BTF of n directions has n^2.
inline constexpr int kImageCount = kDirectionCount * kDirectionCount;

// Coverage pyramids of all n views: view v's at v * shape.total.
std::vector<float> viewCoveragePyramids(const RawBtf& raw, const PyramidShape& shape);

// Fills `matrices[k - first_level][c]` (resized to P_k x n^2) for levels first..last and
// the channels with `channels[c]` true; others are left alone. Throws Error naming the image
// if the raw BTF holds a non-finite value.
void buildLevelMatrices(const RawBtf& raw, const PyramidShape& shape,
                        const std::vector<float>& coverage, BorderMode border, int first_level,
                        int last_level, const std::array<bool, 3>& channels,
                        std::vector<std::array<Eigen::MatrixXf, 3>>& matrices);

}  // namespace btf
