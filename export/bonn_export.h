// An exported BTF as Bonn's DFMF file (export/bonn_btf.h): per RGB channel the 6561 x R^2
// matrix X (row view L + light, column the pixel y R + x) factorized by truncated PCA
// without centring, X ~ U (S V^T) with U the eigen-ABRDFs and S V^T the weights
// (synth/pca.h), which is the truncated SVD the format stores.
#pragma once

#include "export/bonn_btf.h"
#include "export/export_source.h"

#include <array>

namespace btf {

struct BonnExportOptions {
    int components = 16;  // K per channel (fewer where the channel's rank is lower, at least 1)
    int scalar_size = 4;  // 4: float; 2: half (U and S x V rounded before the error is taken)
};

struct BonnExport {
    BonnBtf btf;
    // Mean squared error of the stored factors (after any rounding) against the source, per
    // channel over every value, and their mean: what a reader reconstructing the file gets.
    std::array<double, 3> mse{0.0, 0.0, 0.0};
    double rgb_mse = 0.0;
    // The same from the eigenvalues: (energy - captured) / values, per channel.
    std::array<double, 3> mse_from_eigenvalues{0.0, 0.0, 0.0};
    std::array<int, 3> components{0, 0, 0};  // K_c written
    double seconds = 0.0;
};

// Throws Error when the options are out of range (components 1 .. min(rows, columns); scalar
// size 2 or 4).
BonnExport exportBonn(const ExportSource& source, const BonnExportOptions& options);

}  // namespace btf
