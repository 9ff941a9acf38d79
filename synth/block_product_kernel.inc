// The kernels of synth/block_product.cpp, included once per instruction set inside a
// `#pragma GCC target` region and a namespace of its own, so each copy is compiled for its
// set; BTF_KERNEL_AVX512 picks the one-instruction wide conversion of that set.

// Eight doubles, the lane structure of every product whatever the vector width, held as the
// native vectors of the set: one zmm, two ymm or four xmm registers with the same IEEE
// operations lane by lane. (GCC's own lowering of a 64-byte vector type without AVX-512
// spills every operation through the stack: the AVX2 path ran 7x slower than AVX-512.)
#if defined(BTF_KERNEL_AVX512)
constexpr int kWidth = 8;
#elif defined(BTF_KERNEL_AVX2)
constexpr int kWidth = 4;
#else
constexpr int kWidth = 2;  // SSE2, in every x86-64 CPU; elsewhere GCC's generic vectors
#endif
constexpr int kParts = 8 / kWidth;
typedef double DW __attribute__((vector_size(8 * kWidth)));
typedef float FW __attribute__((vector_size(4 * kWidth)));

struct D8 {
    DW p[kParts];
};

BTF_INLINE D8& operator+=(D8& a, const D8& b) {
    for (int q = 0; q < kParts; ++q) a.p[q] += b.p[q];
    return a;
}

BTF_INLINE D8 operator+(D8 a, const D8& b) {
    return a += b;
}

BTF_INLINE D8 operator*(const D8& a, const D8& b) {
    D8 r;
    for (int q = 0; q < kParts; ++q) r.p[q] = a.p[q] * b.p[q];
    return r;
}

BTF_INLINE D8 operator*(const D8& a, double s) {
    D8 r;
    for (int q = 0; q < kParts; ++q) r.p[q] = a.p[q] * s;
    return r;
}

BTF_INLINE D8 loadWide(const float* p) {
    D8 d;
    // One conversion instruction per vector: GCC's generic conversion of a memcpy'd float
    // vector takes five for AVX-512, and for AVX2 two half-width conversions, an insert and
    // a trip through the stack (the AVX2 path spent 2x its arithmetic's time converting).
#if defined(BTF_KERNEL_AVX512)
    d.p[0] = DW(_mm512_cvtps_pd(_mm256_loadu_ps(p)));
#elif defined(BTF_KERNEL_AVX2)
    for (int q = 0; q < kParts; ++q) d.p[q] = DW(_mm256_cvtps_pd(_mm_loadu_ps(p + q * kWidth)));
#elif defined(BTF_BLOCK_PRODUCT_ISA)  // x86-64: SSE2
    for (int q = 0; q < kParts; ++q) {
        double two_floats;  // the 8 bytes of p[2q], p[2q + 1]
        std::memcpy(&two_floats, p + q * kWidth, sizeof(two_floats));
        d.p[q] = DW(_mm_cvtps_pd(_mm_castpd_ps(_mm_set_sd(two_floats))));
    }
#else
    for (int q = 0; q < kParts; ++q) {
        FW f;
        std::memcpy(&f, p + q * kWidth, sizeof(f));
        d.p[q] = __builtin_convertvector(f, DW);
    }
#endif
    return d;
}

BTF_INLINE D8 load(const double* p) {
    D8 d;
    for (int q = 0; q < kParts; ++q) std::memcpy(&d.p[q], p + q * kWidth, sizeof(DW));
    return d;
}

BTF_INLINE void store(double* p, const D8& d) {
    for (int q = 0; q < kParts; ++q) std::memcpy(p + q * kWidth, &d.p[q], sizeof(DW));
}

BTF_INLINE double lane(const D8& a, int l) {
    return a.p[l / kWidth][l % kWidth];
}

BTF_INLINE double laneSum(const D8& a) {
    return ((lane(a, 0) + lane(a, 1)) + (lane(a, 2) + lane(a, 3))) +
           ((lane(a, 4) + lane(a, 5)) + (lane(a, 6) + lane(a, 7)));
}

// Rows [k0, k1) (multiples of 8) of the dot products of the CB columns from j and the VB
// vectors from i, into their eight lanes at lanes + 8 ((j - first) b + i) (see the header).
template <int CB, int VB>
BTF_INLINE void dotSlab(const BlockProductArgs& a, Index j, Index i, Index k0, Index k1,
                        double* lanes) {
    const Index n = a.rows;
    const float* col[CB];
    const double* vec[VB];
    for (int c = 0; c < CB; ++c) col[c] = a.x + (j + c) * a.stride;
    for (int w = 0; w < VB; ++w) vec[w] = a.v + (i + w) * n;
    D8 acc[CB][VB];
    for (int c = 0; c < CB; ++c)
        for (int w = 0; w < VB; ++w)
            acc[c][w] = load(lanes + 8 * ((j - a.first + c) * a.b + i + w));
    for (Index k = k0; k < k1; k += 8) {
        D8 xs[CB];
        for (int c = 0; c < CB; ++c) xs[c] = loadWide(col[c] + k);
        for (int w = 0; w < VB; ++w) {
            const D8 vs = load(vec[w] + k);
            for (int c = 0; c < CB; ++c) acc[c][w] += xs[c] * vs;
        }
    }
    for (int c = 0; c < CB; ++c)
        for (int w = 0; w < VB; ++w)
            store(lanes + 8 * ((j - a.first + c) * a.b + i + w), acc[c][w]);
}

// Rows [k0, k1) for every column and vector of the chunk.
template <int CB, int VB>
BTF_INLINE void dotRows(const BlockProductArgs& a, Index k0, Index k1, double* lanes) {
    const Index end = a.first + a.count;
    Index j = a.first;
    for (; j + CB <= end; j += CB) {
        Index i = 0;
        for (; i + VB <= a.b; i += VB) dotSlab<CB, VB>(a, j, i, k0, k1, lanes);
        for (; i < a.b; ++i) dotSlab<CB, 1>(a, j, i, k0, k1, lanes);
    }
    for (; j < end; ++j)
        for (Index i = 0; i < a.b; ++i) dotSlab<1, 1>(a, j, i, k0, k1, lanes);
}

// half's rows of the chunk: the lanes of slabs of rows small enough that the vectors' part
// stays in the first-level cache while every column of the chunk passes over it.
template <int CB, int VB>
BTF_INLINE void dots(const BlockProductArgs& a, double* lanes) {
    constexpr Index kSlab = 128;
    const Index n = a.rows, n8 = n - n % 8;
    for (Index k = 0; k < n8; k += kSlab) dotRows<CB, VB>(a, k, std::min(k + kSlab, n8), lanes);
    for (Index r = 0; r < a.count; ++r)
        for (Index i = 0; i < a.b; ++i) {
            const float* col = a.x + (a.first + r) * a.stride;
            const double* vec = a.v + i * n;
            double s = laneSum(load(lanes + 8 * (r * a.b + i)));
            for (Index k = n8; k < n; ++k) s += double(col[k]) * vec[k];
            a.half[(a.first + r) + i * a.half_rows] = s;
        }
}

// part's rows [k, k + 8 RB) for the VB vectors from i.
template <int RB, int VB>
BTF_INLINE void updates(const BlockProductArgs& a, Index k, Index i) {
    const Index n = a.rows;
    D8 t[RB][VB] = {};
    for (Index r = 0; r < a.count; ++r) {
        const float* col = a.x + (a.first + r) * a.stride + k;
        const double* h = a.half + (a.first + r) + i * a.half_rows;
        D8 xs[RB];
        for (int q = 0; q < RB; ++q) xs[q] = loadWide(col + 8 * q);
        for (int w = 0; w < VB; ++w) {
            const double hw = h[w * a.half_rows];
            for (int q = 0; q < RB; ++q) t[q][w] += xs[q] * hw;
        }
    }
    for (int w = 0; w < VB; ++w)
        for (int q = 0; q < RB; ++q) {
            double* out = a.part + (i + w) * n + k + 8 * q;
            store(out, load(out) + t[q][w]);
        }
}

// The rows past the last multiple of 8, one element at a time in the same order.
BTF_INLINE void tailUpdates(const BlockProductArgs& a, Index from) {
    const Index n = a.rows;
    for (Index i = 0; i < a.b; ++i)
        for (Index k = from; k < n; ++k) {
            double t = 0.0;
            for (Index r = 0; r < a.count; ++r)
                t += double(a.x[(a.first + r) * a.stride + k]) *
                     a.half[(a.first + r) + i * a.half_rows];
            a.part[i * n + k] += t;
        }
}

// The whole product with blocks of CB columns x VB vectors for the dots and 8 RB rows x UB
// vectors for the updates, sized to the register file; edges take blocks of one.
template <int CB, int VB, int RB, int UB>
BTF_INLINE void run(const BlockProductArgs& a, double* lanes) {
    dots<CB, VB>(a, lanes);
    const Index n8 = a.rows - a.rows % 8;
    Index k = 0;
    for (; k + 8 * RB <= n8; k += 8 * RB) {
        Index i = 0;
        for (; i + UB <= a.b; i += UB) updates<RB, UB>(a, k, i);
        if (UB > 4 && i + 4 <= a.b) {  // the block solvers' blocks of 4
            updates<RB, 4>(a, k, i);
            i += 4;
        }
        for (; i < a.b; ++i) updates<RB, 1>(a, k, i);
    }
    for (; k < n8; k += 8)
        for (Index i = 0; i < a.b; ++i) updates<1, 1>(a, k, i);
    tailUpdates(a, n8);
}
