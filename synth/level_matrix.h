// The PCA data matrices of the filtered BTF (thesis 3.3.2): for pyramid level k and channel
// c, a P_k x n^2 matrix (P_k = s_k^2 pixels, n the raw BTF's direction count, 6561 for the
// default set) whose column j = view * n + light is level k
// of image j's filter pyramid in channel c (synth/pyramid.h), so row p is pixel p's ABRDF.
// Built straight from the raw RGB, image by image in parallel, without a converted copy of
// the whole BTF; or, where the raw BTF is not needed afterwards, in the raw BTF's own memory
// (ConsumedRaw).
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

// A raw BTF's RGB taken over by stage 2, channel by channel Y, Cb, Cr: each channel's level-0
// matrix is built while the buffer gives back the same number of bytes, so the level-0
// matrix never lives beside the whole raw BTF. The values are those buildLevelMatrices
// computes, bit for bit. The buffer holds, per image j, the channels not yet taken: before
// Y, its interleaved RGB (3 P floats at 3 j P); before channel c > 0, the planes of channels
// c..2 as rgbToYCbCrPlane wrote them ((3 - c) P floats at (3 - c) j P).
class ConsumedRaw {
public:
    // Takes raw.rgb (left empty); the mask, resolution and direction set stay in raw.
    explicit ConsumedRaw(RawBtf& raw);

    int nextChannel() const { return channel_; }  // 3 once every channel is taken

    // As buildLevelMatrices for the next channel only (its coarser levels, typically).
    void buildLevels(const PyramidShape& shape, const std::vector<float>& coverage,
                     BorderMode border, int first_level, int last_level,
                     std::vector<std::array<Eigen::MatrixXf, 3>>& matrices) const;

    // The next channel's level-0 matrix (P x n^2). View by view, the later channels' planes
    // move to the buffer's front and the pages between them and the views still to read are
    // given back to the system; after Cr the buffer is freed.
    Eigen::MatrixXf takeLevel0(const PyramidShape& shape, const std::vector<float>& coverage,
                               BorderMode border);

    // Bytes of the buffer resident or still to be written (its live records), for tests.
    size_t liveBytes() const;

private:
    std::vector<float> buffer_;
    int n_ = 0;
    size_t pixels_ = 0;
    int channel_ = 0;
};

}  // namespace btf
