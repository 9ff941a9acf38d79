// The block product at the heart of the PCA's block solvers (synth/pca.cpp): for a chunk of
// columns of the float data matrix X and a block V of double vectors, both halves of
// X X^T V in one visit of the chunk, while it is in cache.
//
// Results are defined element by element, so they are the same bit for bit on every
// instruction set the code is built for (it picks AVX-512 or AVX2 code paths when the CPU
// has them; the file is compiled without contraction into fused multiply-adds):
//   half(j, i) = ((l0 + l1) + (l2 + l3)) + ((l4 + l5) + (l6 + l7)), then + the rows past the
//                last multiple of 8 one by one, with lane l the sum in row order of
//                double(X(k, j)) V(k, i) over the rows k = l mod 8;
//   part(k, i) += t, t the sum in column order of double(X(k, j)) half(j, i) over the chunk.
#pragma once

#include <cstddef>

namespace btf {

struct BlockProductArgs {
    const float* x = nullptr;  // X, column-major: column j at x + j stride, `rows` long
    std::ptrdiff_t rows = 0, stride = 0;
    std::ptrdiff_t first = 0, count = 0;  // the chunk: columns [first, first + count)
    const double* v = nullptr;            // V, rows x b, column-major
    std::ptrdiff_t b = 0;
    double* half = nullptr;  // H, column-major with leading dimension half_rows (>= first + count)
    std::ptrdiff_t half_rows = 0;
    double* part = nullptr;  // rows x b, column-major, accumulated into
};

// half's rows [first, first + count) = X_chunk^T V; part += X_chunk half_chunk.
void blockProduct(const BlockProductArgs& a);

// The instruction set blockProduct runs with on this CPU: "avx512f", "avx2" or "baseline".
const char* blockProductIsa();

// blockProduct on the code path of `isa` (one of those names); false, doing nothing, where
// the build or this CPU has no such path (tests compare the paths).
bool blockProductWith(const char* isa, const BlockProductArgs& a);

}  // namespace btf
