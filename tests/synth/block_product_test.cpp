#include "synth/block_product.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace btf {
namespace {

using Index = std::ptrdiff_t;

struct Problem {
    Index rows, stride, columns, first, count, b;
    std::vector<float> x;
    std::vector<double> v, half, part;

    Problem(Index rows_, Index columns_, Index first_, Index count_, Index b_, unsigned seed)
        : rows(rows_), stride(rows_ + 3), columns(columns_), first(first_), count(count_), b(b_) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(-1.0f, 1.0f);
        x.resize(size_t(stride * columns));
        for (float& e : x) e = u(rng);
        v.resize(size_t(rows * b));
        for (double& e : v) e = double(u(rng)) + double(u(rng)) * 1e-9;
        half.assign(size_t(columns * b), -7.0);
        part.resize(size_t(rows * b));
        for (double& e : part) e = double(u(rng));
    }

    BlockProductArgs args() {
        BlockProductArgs a;
        a.x = x.data();
        a.rows = rows;
        a.stride = stride;
        a.first = first;
        a.count = count;
        a.v = v.data();
        a.b = b;
        a.half = half.data();
        a.half_rows = columns;
        a.part = part.data();
        return a;
    }
};

// The header's definition, one element at a time.
void reference(Problem& p) {
    const Index n8 = p.rows - p.rows % 8;
    for (Index j = p.first; j < p.first + p.count; ++j)
        for (Index i = 0; i < p.b; ++i) {
            double lane[8] = {0, 0, 0, 0, 0, 0, 0, 0};
            for (Index k = 0; k < n8; ++k)
                lane[k % 8] += double(p.x[size_t(j * p.stride + k)]) * p.v[size_t(i * p.rows + k)];
            double s = ((lane[0] + lane[1]) + (lane[2] + lane[3])) +
                       ((lane[4] + lane[5]) + (lane[6] + lane[7]));
            for (Index k = n8; k < p.rows; ++k)
                s += double(p.x[size_t(j * p.stride + k)]) * p.v[size_t(i * p.rows + k)];
            p.half[size_t(j + i * p.columns)] = s;
        }
    for (Index i = 0; i < p.b; ++i)
        for (Index k = 0; k < p.rows; ++k) {
            double t = 0.0;
            for (Index j = p.first; j < p.first + p.count; ++j)
                t += double(p.x[size_t(j * p.stride + k)]) * p.half[size_t(j + i * p.columns)];
            p.part[size_t(i * p.rows + k)] += t;
        }
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Every code path this CPU has gives the header's definition bit for bit, on shapes that hit
// each block size and edge: rows past a multiple of 8 and of a row block, chunks and vector
// counts that are not multiples of the blocks, a chunk that does not start at column 0.
TEST(BlockProduct, EveryCodePathGivesTheDefinitionBitForBit) {
    struct Shape {
        Index rows, columns, first, count, b;
    };
    const Shape shapes[] = {{64, 16, 0, 16, 8}, {37, 9, 2, 7, 5}, {256, 70, 3, 64, 24},
                            {7, 5, 1, 3, 3},    {24, 6, 0, 6, 1}, {129, 12, 4, 5, 9}};
    int paths_run = 0;
    for (const char* isa : {"baseline", "avx2", "avx512f"}) {
        unsigned seed = 1;
        for (const Shape& s : shapes) {
            Problem expected(s.rows, s.columns, s.first, s.count, s.b, seed);
            Problem got(s.rows, s.columns, s.first, s.count, s.b, seed++);
            reference(expected);
            if (!blockProductWith(isa, got.args())) break;  // no such path here
            EXPECT_TRUE(sameBits(got.half, expected.half)) << isa << ", " << s.rows << " rows";
            EXPECT_TRUE(sameBits(got.part, expected.part)) << isa << ", " << s.rows << " rows";
        }
        if (blockProductWith(isa, Problem(8, 1, 0, 1, 1, 0).args())) ++paths_run;
    }
    EXPECT_GE(paths_run, 1);  // the baseline path exists everywhere
}

// The path blockProduct picks is one of the named ones, and it is what it runs.
TEST(BlockProduct, TheChosenPathIsNamedAndUsed) {
    const std::string isa = blockProductIsa();
    EXPECT_TRUE(isa == "baseline" || isa == "avx2" || isa == "avx512f") << isa;
    Problem a(100, 10, 1, 8, 6, 11), b(100, 10, 1, 8, 6, 11);
    blockProduct(a.args());
    ASSERT_TRUE(blockProductWith(isa.c_str(), b.args()));
    EXPECT_TRUE(sameBits(a.half, b.half));
    EXPECT_TRUE(sameBits(a.part, b.part));
}

}  // namespace
}  // namespace btf
