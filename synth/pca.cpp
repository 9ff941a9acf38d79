#include "synth/pca.h"

#include "core/log.h"
#include "synth/block_product.h"
#include "synth/rng.h"

#include <Spectra/SymEigsSolver.h>
#include <tbb/parallel_for.h>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace btf {
namespace {

using Eigen::Index;
using MatrixRef = Eigen::Ref<const Eigen::MatrixXf>;

// The work is split into this many pieces whatever the thread count, and partial sums are
// added in piece order, so results are bit-identical for any --threads.
constexpr int kPieces = 16;

Index pieceBegin(Index n, int piece) {
    return n * piece / kPieces;
}

// The matrix-free products' two kernels, also built for AVX2 where GCC can (picked when the
// program loads). The results are the baseline build's bit for bit: AVX2 without FMA does the
// same IEEE multiplies and adds, each accumulator of the dot product in its own lane, and
// the compiler reassociates nothing. A product took 8.3 ms instead of 10.5 on stones' level 0.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define BTF_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define BTF_AVX2_CLONES
#endif

// sum a[i] b[i] in double. Four accumulators break the dependency chain.
BTF_AVX2_CLONES double dotFloatDouble(const float* a, const double* b, Index n) {
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    Index i = 0;
    for (; i + 4 <= n; i += 4) {
        s0 += double(a[i]) * b[i];
        s1 += double(a[i + 1]) * b[i + 1];
        s2 += double(a[i + 2]) * b[i + 2];
        s3 += double(a[i + 3]) * b[i + 3];
    }
    for (; i < n; ++i) s0 += double(a[i]) * b[i];
    return (s0 + s1) + (s2 + s3);
}

BTF_AVX2_CLONES void axpyFloatDouble(double s, const float* a, double* y, Index n) {
    for (Index i = 0; i < n; ++i) y[i] += s * double(a[i]);
}

typedef double Double4 __attribute__((vector_size(32)));
typedef float Float4 __attribute__((vector_size(16)));

// Four columns' turns of the pixel-space product at once, each as dotFloatDouble and then
// axpyFloatDouble compute it bit for bit (lane l of a dot sums the elements i = l mod 4, the
// updates of y go in column order), so that four dot products' dependency chains overlap
// and y is read once for the four updates.
BTF_AVX2_CLONES void dotAxpyFour(const float* const* columns, const double* x, double* y, Index n) {
    Double4 acc[4] = {};
    const Index n4 = n - n % 4;
    for (Index i = 0; i < n4; i += 4) {
        Double4 xs;
        std::memcpy(&xs, x + i, sizeof(xs));
        for (int k = 0; k < 4; ++k) {
            Float4 c;
            std::memcpy(&c, columns[k] + i, sizeof(c));
            acc[k] += __builtin_convertvector(c, Double4) * xs;
        }
    }
    double s[4];
    for (int k = 0; k < 4; ++k) {
        double s0 = acc[k][0];
        for (Index i = n4; i < n; ++i) s0 += double(columns[k][i]) * x[i];
        s[k] = (s0 + acc[k][1]) + (acc[k][2] + acc[k][3]);
    }
    for (Index i = 0; i < n; ++i) {
        double v = y[i];
        for (int k = 0; k < 4; ++k) v += s[k] * double(columns[k][i]);
        y[i] = v;
    }
}

// x -> X (X^T x), dimension P: one pass over X per product, each column read once for its
// scalar product and its update while it is in cache.
class PixelSpaceOperator {
public:
    using Scalar = double;
    explicit PixelSpaceOperator(const MatrixRef& data)
        : data_(data), partial_(data.rows(), kPieces) {}
    Index rows() const { return data_.rows(); }
    Index cols() const { return data_.rows(); }
    void perform_op(const double* x_in, double* y_out) const {
        const Index p = data_.rows(), d = data_.cols();
        tbb::parallel_for(0, kPieces, [&](int piece) {
            double* part = partial_.col(piece).data();
            std::fill(part, part + p, 0.0);
            const Index end = pieceBegin(d, piece + 1);
            Index j = pieceBegin(d, piece);
            for (; j + 4 <= end; j += 4) {
                const float* four[4] = {data_.col(j).data(), data_.col(j + 1).data(),
                                        data_.col(j + 2).data(), data_.col(j + 3).data()};
                dotAxpyFour(four, x_in, part, p);
            }
            for (; j < end; ++j) {
                const float* column = data_.col(j).data();
                axpyFloatDouble(dotFloatDouble(column, x_in, p), column, part, p);
            }
        });
        Eigen::Map<Eigen::VectorXd> y(y_out, p);
        y = partial_.col(0);
        for (int piece = 1; piece < kPieces; ++piece) y += partial_.col(piece);
    }

private:
    const MatrixRef& data_;
    mutable Eigen::MatrixXd partial_;
};

// x -> X^T (X x), dimension D, for P > D: t = X x (pieces over columns), then y_j = X_j . t.
class DirectionSpaceOperator {
public:
    using Scalar = double;
    explicit DirectionSpaceOperator(const MatrixRef& data)
        : data_(data), partial_(data.rows(), kPieces), t_(data.rows()) {}
    Index rows() const { return data_.cols(); }
    Index cols() const { return data_.cols(); }
    void perform_op(const double* x_in, double* y_out) const {
        const Index p = data_.rows(), d = data_.cols();
        tbb::parallel_for(0, kPieces, [&](int piece) {
            double* part = partial_.col(piece).data();
            std::fill(part, part + p, 0.0);
            for (Index j = pieceBegin(d, piece); j < pieceBegin(d, piece + 1); ++j)
                axpyFloatDouble(x_in[j], data_.col(j).data(), part, p);
        });
        t_ = partial_.col(0);
        for (int piece = 1; piece < kPieces; ++piece) t_ += partial_.col(piece);
        tbb::parallel_for(0, kPieces, [&](int piece) {
            for (Index j = pieceBegin(d, piece); j < pieceBegin(d, piece + 1); ++j)
                y_out[j] = dotFloatDouble(data_.col(j).data(), t_.data(), p);
        });
    }

private:
    const MatrixRef& data_;
    mutable Eigen::MatrixXd partial_;
    mutable Eigen::VectorXd t_;
};

// x -> G x for an explicit symmetric Gram matrix, rows in parallel pieces.
class GramOperator {
public:
    using Scalar = double;
    explicit GramOperator(const Eigen::MatrixXd& gram) : gram_(gram) {}
    Index rows() const { return gram_.rows(); }
    Index cols() const { return gram_.cols(); }
    void perform_op(const double* x_in, double* y_out) const {
        const Index n = gram_.rows();
        Eigen::Map<const Eigen::VectorXd> x(x_in, n);
        // G is symmetric: row block r of G x equals (columns r of G)^T x, and columns are
        // contiguous in memory.
        tbb::parallel_for(0, kPieces, [&](int piece) {
            const Index b = pieceBegin(n, piece), e = pieceBegin(n, piece + 1);
            Eigen::Map<Eigen::VectorXd>(y_out + b, e - b).noalias() =
                gram_.middleCols(b, e - b).transpose() * x;
        });
    }

private:
    const Eigen::MatrixXd& gram_;
};

template <class Operator>
bool runSpectra(Operator& op, int nev, double tolerance, Eigen::MatrixXd& vectors,
                Eigen::VectorXd& values, long& products) {
    const Index dim = op.rows();
    // Spectra asks for nev < ncv <= dim; about 2 nev + 1 is its recommendation, and a floor of
    // nev + 20 keeps few-component channels from restarting too often.
    Index ncv = std::min<Index>(dim, std::max<Index>(2 * nev + 1, nev + 20));
    for (int attempt = 0; attempt < 3; ++attempt) {
        Spectra::SymEigsSolver<Operator> solver(op, nev, ncv);
        solver.init();
        solver.compute(Spectra::SortRule::LargestAlge, 1000, tolerance,
                       Spectra::SortRule::LargestAlge);
        products += long(solver.num_operations());
        if (solver.info() == Spectra::CompInfo::Successful) {
            values = solver.eigenvalues();
            vectors = solver.eigenvectors();
            return true;
        }
        if (ncv == dim) break;
        ncv = std::min<Index>(dim, 2 * ncv);
    }
    return false;
}

// Orthonormal columns spanning `basis` in order (thin QR), each with the sign of its input.
Eigen::MatrixXd orthonormalize(const Eigen::MatrixXd& basis) {
    const Index n = basis.rows(), k = basis.cols();
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(basis);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, k);
    for (Index j = 0; j < k; ++j)
        if (q.col(j).dot(basis.col(j)) < 0.0) q.col(j) = -q.col(j);
    return q;
}

// Vectors a warm start carries: the n wanted and kWarmStartOversampling n more, within half
// the dimension (span[Q, Y] must fit).
Index warmStartBlock(Index n, Index dim) {
    const Index extra = Index(std::ceil(kWarmStartOversampling * double(n)));
    return std::max<Index>(n, std::min<Index>(n + extra, dim / 2));
}

// Block products for the warm start (pca.h, "Warm start"): for m x b vectors V on the small
// side, H = X^T V (D x b) and A V = X H in pixel space (m = P), H = X V (P x b) and
// A V = X^T H in direction space (m = D). X is cut into chunks of whole columns (pixel
// space) or rows (direction space), C (m x c) = the chunk as columns of the small side; then
// H's rows for the chunk are C^T V and A V gains C (C^T V), both while C is in cache. Pixel
// space reads the float columns as they are (synth/block_product.h, its own vector code);
// direction space converts the chunk to double for Eigen's GEMMs. Fixed pieces and ordered
// sums keep it thread-count independent.
class BlockOperator {
public:
    explicit BlockOperator(const MatrixRef& data)
        : data_(data), pixel_space_(data.rows() <= data.cols()) {}
    Index dim() const { return pixel_space_ ? data_.rows() : data_.cols(); }
    Index other() const { return pixel_space_ ? data_.cols() : data_.rows(); }

    // half = H (other x b), product = A V (m x b).
    void apply(const Eigen::MatrixXd& v, Eigen::MatrixXd& half, Eigen::MatrixXd& product) {
        const Index m = dim(), n = other(), b = v.cols();
        half.resize(n, b);
        partial_.resize(kPieces);
        tbb::parallel_for(0, kPieces, [&](int piece) {
            Eigen::MatrixXd& part = partial_[size_t(piece)];
            part.setZero(m, b);
            Eigen::MatrixXd chunk;
            const Index end = pieceBegin(n, piece + 1), step = chunkColumns(b);
            for (Index first = pieceBegin(n, piece); first < end; first += step) {
                const Index count = std::min(step, end - first);
                if (pixel_space_) {
                    blockChunk(v, first, count, half, part);
                    continue;
                }
                chunk = data_.middleRows(first, count).transpose().cast<double>();
                half.middleRows(first, count).noalias() = chunk.transpose() * v;
                part.noalias() += chunk * half.middleRows(first, count);
            }
        });
        product = partial_[0];
        for (int piece = 1; piece < kPieces; ++piece) product += partial_[size_t(piece)];
    }

private:
    // Pixel space: the chunk's columns of X are read as they are (synth/block_product.h).
    void blockChunk(const Eigen::MatrixXd& v, Index first, Index count, Eigen::MatrixXd& half,
                    Eigen::MatrixXd& part) const {
        BlockProductArgs args;
        args.x = data_.data();
        args.rows = data_.rows();
        args.stride = data_.outerStride();
        args.first = first;
        args.count = count;
        args.v = v.data();
        args.b = v.cols();
        args.half = half.data();
        args.half_rows = half.rows();
        args.part = part.data();
        blockProduct(args);
    }

    // Columns (rows in direction space) per chunk, so that the chunk stays in cache between
    // the two halves: 64 of a 4096-pixel level are 2 MiB of doubles in direction space. The
    // block kernel reads a pixel-space chunk twice from the cache it fits: 8 columns (128 KiB
    // of a 4096-pixel level) for a few vectors, 32 to reuse each read across many (on a
    // random 4096 x 6561 matrix, b = 4: 10 ms with 8 against 18 with 64; b = 24: 105 ms with 8
    // against 90 with 64; one run each, both cores, while another job ran).
    Index chunkColumns(Index b) const { return !pixel_space_ ? 64 : b <= 8 ? 8 : 32; }
    const MatrixRef& data_;
    bool pixel_space_;
    std::vector<Eigen::MatrixXd> partial_;
};

// Orthonormal columns spanning the part of `r` outside span(q) (q orthonormal): classical
// Gram-Schmidt against q and the columns taken so far, twice (the second pass removes what
// rounding left of the first), dropping columns that lie in the span already. In the last
// steps the residual is tiny, so its directions carry rounding of relative 1e-16 / (their
// norm); columns below 1e-10 of their norm before projection are dropped rather than
// normalised into noise.
Eigen::MatrixXd orthonormalComplement(const Eigen::MatrixXd& q, const Eigen::MatrixXd& r) {
    Eigen::MatrixXd out(r.rows(), r.cols());
    Index taken = 0;
    for (Index j = 0; j < r.cols(); ++j) {
        Eigen::VectorXd v = r.col(j);
        const double before = v.norm();
        if (!(before > 0.0)) continue;
        for (int pass = 0; pass < 2; ++pass) {
            v -= q * (q.transpose() * v);
            if (taken > 0) v -= out.leftCols(taken) * (out.leftCols(taken).transpose() * v);
        }
        const double after = v.norm();
        if (!(after > 1e-10 * before)) continue;
        out.col(taken++) = v / after;
    }
    return out.leftCols(taken);
}

// The eigenpairs of a projected matrix (k x k), descending: the Ritz values theta and the
// coefficients rot of the Ritz vectors in the basis.
void ritzPairs(const Eigen::MatrixXd& projected, Eigen::VectorXd& theta, Eigen::MatrixXd& rot) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(projected);
    const Index k = projected.rows();
    rot.resize(k, k);
    theta.resize(k);
    for (Index j = 0; j < k; ++j) {  // Eigen sorts ascending
        rot.col(j) = eig.eigenvectors().col(k - 1 - j);
        theta[j] = eig.eigenvalues()[k - 1 - j];
    }
}

// Warm start: refines `start` (m x n, the previous result's vectors on the small side) to
// the leading n eigenvectors of A by block Krylov steps (pca.h, "Warm start"). vectors:
// m x n; values: their Ritz values, descending; half: H of the vectors (X^T U in pixel
// space: the unnormalised eigen-ABRDFs).
void warmStartEigen(const MatrixRef& data, const Eigen::MatrixXd& start, const PcaOptions& options,
                    Eigen::MatrixXd& vectors, Eigen::VectorXd& values, Eigen::MatrixXd& half,
                    Eigen::MatrixXd& image, long& products, int& steps) {
    BlockOperator op(data);
    const Index n = start.cols();
    Eigen::MatrixXd q = orthonormalize(start), aq, tq;
    op.apply(q, tq, aq);
    products += long(q.cols());
    // Rayleigh-Ritz on span(basis), keeping the leading `block` Ritz vectors (pca.h: the
    // n wanted and kWarmStartOversampling more). M = H^T H is the projected A (A = H^T H) and
    // is formed from the half products, so it is positive semi-definite to rounding.
    const Index block = warmStartBlock(n, op.dim());
    double turned = 0.0;
    const auto rayleighRitz = [&](const Eigen::MatrixXd& basis, const Eigen::MatrixXd& a_basis,
                                  const Eigen::MatrixXd& h_basis) {
        Eigen::MatrixXd all;
        Eigen::VectorXd theta;
        ritzPairs(h_basis.transpose() * h_basis, theta, all);
        const Index k = theta.size(), keep = std::min(k, block), old = q.cols();
        const Eigen::MatrixXd rot = all.leftCols(keep);
        values = theta.head(keep);
        // The leading n new vectors' part outside the old span (the old Q is the first
        // columns of the basis, orthonormal to the rest): the sine of how far the step
        // turned the wanted subspace (Frobenius, so at least the largest angle's).
        turned = rot.bottomRows(k - old).leftCols(n).norm();
        q = basis * rot;
        aq = a_basis * rot;
        tq = h_basis * rot;
    };
    rayleighRitz(q, aq, tq);  // orders the start
    for (steps = 0; steps < options.warm_max_steps; ++steps) {
        // The residual of the Ritz pairs, A Q - Q Theta, is A Q outside span(Q).
        const Eigen::MatrixXd y = orthonormalComplement(q, aq);
        if (y.cols() == 0) break;  // span(Q) is invariant: exact
        Eigen::MatrixXd ay, ty;
        op.apply(y, ty, ay);
        products += long(y.cols());
        const Index k = q.cols() + y.cols();
        Eigen::MatrixXd basis(q.rows(), k), a_basis(q.rows(), k), h_basis(tq.rows(), k);
        basis << q, y;
        a_basis << aq, ay;
        h_basis << tq, ty;
        rayleighRitz(basis, a_basis, h_basis);
        if (!(turned > options.warm_tolerance)) {
            ++steps;
            break;
        }
    }
    vectors = q.leftCols(n);
    half = tq.leftCols(n);
    image = aq.leftCols(n);
    values.conservativeResize(n);
}

// A fixed pseudo-random m x b block, entries uniform in [-1, 1): the cold block solver's
// start, the same on every run (a random start has a part along every eigenvector).
Eigen::MatrixXd randomBlock(Index m, Index b) {
    Eigen::MatrixXd start(m, b);
    for (Index j = 0; j < b; ++j)
        for (Index i = 0; i < m; ++i) {
            const uint64_t bits = mix64(uint64_t(j) * uint64_t(m) + uint64_t(i) + 1);
            start(i, j) = double(bits >> 11) * 0x1p-52 - 1.0;
        }
    return start;
}

// The Krylov basis of the block Lanczos solver with A applied to it: V (m x k, orthonormal),
// A V, H = the half products of V (X^T V in pixel space) and the projected A, V^T A V = H^T H
// (positive semi-definite to rounding), kept up to date block by block.
struct KrylovBasis {
    Eigen::MatrixXd v, av, h, projected;

    void append(const Eigen::MatrixXd& block, const Eigen::MatrixXd& a_block,
                const Eigen::MatrixXd& h_block) {
        const Index k = v.cols(), b = block.cols();
        const Eigen::MatrixXd cross = h.transpose() * h_block;  // k x b
        v.conservativeResize(block.rows(), k + b);
        av.conservativeResize(a_block.rows(), k + b);
        h.conservativeResize(h_block.rows(), k + b);
        projected.conservativeResize(k + b, k + b);
        v.rightCols(b) = block;
        av.rightCols(b) = a_block;
        h.rightCols(b) = h_block;
        projected.topRightCorner(k, b) = cross;
        projected.bottomLeftCorner(b, k) = cross.transpose();
        projected.bottomRightCorner(b, b) = h_block.transpose() * h_block;
    }
    void rotate(const Eigen::MatrixXd& s) {
        v = v * s;
        av = av * s;
        h = h * s;
        projected = h.transpose() * h;
    }
    // ||A y - theta y|| of the Ritz pair with coefficients s (y = V s), explicitly.
    double residual(const Eigen::VectorXd& s, double theta) const {
        return (av * s - theta * (v * s)).norm();
    }
};

// Cold block Lanczos (pca.h, "Solvers"): the basis grows by blocks of kLanczosBlock vectors,
// A applied to the newest block only (one pass over X for the block); each step's
// Rayleigh-Ritz on the whole basis checks the n leading Ritz pairs' residuals, ||A y - theta
// y|| <= tolerance theta (Spectra's test); a full basis restarts thick, from its leading Ritz
// vectors. The next block is A's newest block outside the basis: in exact arithmetic every
// Ritz residual lies in its span, as C s_new (C = next^T A block, s_new a pair's coefficients
// on the newest block), which estimates the residuals cheaply; the pairs that pass are
// checked explicitly before the solve ends. False when it does not converge within the step
// cap (the caller falls back).
bool blockLanczos(const MatrixRef& data, Index n, double tolerance, Eigen::MatrixXd& vectors,
                  Eigen::VectorXd& values, Eigen::MatrixXd& half, Eigen::MatrixXd& image,
                  long& products, long& passes) {
    BlockOperator op(data);
    const Index m = op.dim(), b = std::min<Index>(kLanczosBlock, m);
    const Index full = std::min<Index>(m, std::max<Index>(2 * n + 2 * b, n + 6 * b));
    const Index keep = std::min<Index>(full - b, n + std::max<Index>(b, n / 2));
    KrylovBasis basis;
    Eigen::MatrixXd block = orthonormalize(randomBlock(m, b)), rot;
    Eigen::VectorXd theta;
    for (int step = 0; step < kLanczosMaxSteps && block.cols() > 0; ++step) {
        Eigen::MatrixXd a_block, h_block;
        op.apply(block, h_block, a_block);
        products += long(block.cols());
        ++passes;
        basis.append(block, a_block, h_block);
        // The next block before any restart: A's newest block outside the whole basis.
        const Eigen::MatrixXd next = orthonormalComplement(basis.v, a_block);
        const Eigen::MatrixXd coupling = next.transpose() * a_block;
        ritzPairs(basis.projected, theta, rot);
        const Index k = theta.size(), newest = block.cols();
        const double floor = kPcaRankTolerance * std::max(theta[0], 0.0);
        const auto small = [&](Index j, double residual) {
            return residual <= tolerance * std::max(theta[j], floor);
        };
        // An invariant basis (no next block) holds exact eigenpairs: the rank, if below n.
        const bool invariant = next.cols() == 0;
        bool converged = invariant || k >= n;
        for (Index j = 0; j < std::min(n, k) && converged && !invariant; ++j)
            converged = small(j, (coupling * rot.col(j).tail(newest)).norm());
        for (Index j = 0; j < std::min(n, k) && converged && !invariant; ++j)
            converged = small(j, basis.residual(rot.col(j), theta[j]));
        if (converged) {
            const Index wanted = std::min(n, k);
            vectors = basis.v * rot.leftCols(wanted);
            half = basis.h * rot.leftCols(wanted);
            image = basis.av * rot.leftCols(wanted);
            values = theta.head(wanted);
            return true;
        }
        if (k + next.cols() > full) basis.rotate(rot.leftCols(std::min(keep, k)));
        block = next;
    }
    return false;
}

// Leading `count` eigenpairs of a symmetric matrix, descending, by the dense solver.
void denseEigen(const Eigen::MatrixXd& gram, int count, Eigen::MatrixXd& vectors,
                Eigen::VectorXd& values) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram);
    const Index n = gram.rows();
    values.resize(count);
    vectors.resize(n, count);
    for (int j = 0; j < count; ++j) {  // Eigen sorts ascending
        values[j] = solver.eigenvalues()[n - 1 - j];
        vectors.col(j) = solver.eigenvectors().col(n - 1 - j);
    }
}

double sumOfSquares(const MatrixRef& data) {
    std::vector<double> partial(kPieces, 0.0);
    const Index d = data.cols(), p = data.rows();
    tbb::parallel_for(0, kPieces, [&](int piece) {
        // Eight sums of rows i mod 8, so that the loop runs as vector code, not one long chain
        // of dependent adds.
        double lanes[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        const Index p8 = p - p % 8;
        for (Index j = pieceBegin(d, piece); j < pieceBegin(d, piece + 1); ++j) {
            const float* column = data.col(j).data();
            for (Index i = 0; i < p8; i += 8)
                for (int l = 0; l < 8; ++l) lanes[l] += double(column[i + l]) * column[i + l];
            for (Index i = p8; i < p; ++i) lanes[i % 8] += double(column[i]) * column[i];
        }
        partial[piece] = ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) +
                         ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7]));
    });
    double total = 0.0;
    for (double s : partial) total += s;
    return total;
}

}  // namespace

const char* pcaMethodName(PcaMethod method) {
    switch (method) {
        case PcaMethod::Auto:
            return "auto";
        case PcaMethod::MatrixFree:
            return "matrix-free";
        case PcaMethod::GramSpectra:
            return "gram-spectra";
        case PcaMethod::Dense:
            return "dense";
        case PcaMethod::WarmStart:
            return "warm-start";
        case PcaMethod::BlockLanczos:
            return "block-lanczos";
    }
    return "?";
}

Eigen::MatrixXd gramMatrix(const MatrixRef& data) {
    const bool pixel_space = data.rows() <= data.cols();
    const Index n = pixel_space ? data.rows() : data.cols();
    const Index inner = pixel_space ? data.cols() : data.rows();
    Eigen::MatrixXd gram(n, n);
    constexpr Index kBlock = 256;
    const Index blocks = (n + kBlock - 1) / kBlock;
    std::vector<std::pair<Index, Index>> tiles;
    for (Index a = 0; a < blocks; ++a)
        for (Index b = a; b < blocks; ++b) tiles.push_back({a, b});
    // Few tiles (a small level's Gram matrix is one): each is also split along the inner
    // dimension so every thread has work; the pieces are added in order, whatever the threads.
    const Index pieces = std::max<Index>(1, kPieces / Index(tiles.size()));
    std::vector<Eigen::MatrixXd> partial(tiles.size() * size_t(pieces));
    tbb::parallel_for(size_t(0), partial.size(), [&](size_t job) {
        const size_t t = job / size_t(pieces);
        const Index piece = Index(job % size_t(pieces));
        const Index a0 = tiles[t].first * kBlock, b0 = tiles[t].second * kBlock;
        const Index na = std::min(kBlock, n - a0), nb = std::min(kBlock, n - b0);
        const Index i0 = inner * piece / pieces, ni = inner * (piece + 1) / pieces - i0;
        // Double products: a float Gram matrix would carry rounding of 1e-7 of its largest
        // eigenvalue into every eigenvalue, and rank detection needs far less.
        const auto rowsAsDouble = [&](Index first, Index count) {
            return pixel_space ? Eigen::MatrixXd(data.block(first, i0, count, ni).cast<double>())
                               : Eigen::MatrixXd(
                                     data.block(i0, first, ni, count).transpose().cast<double>());
        };
        const Eigen::MatrixXd a = rowsAsDouble(a0, na);
        // A diagonal tile's two sides are the same rows: converted once (fresh pages fault).
        const Eigen::MatrixXd b = a0 == b0 ? Eigen::MatrixXd() : rowsAsDouble(b0, nb);
        partial[job] = a * (a0 == b0 ? a : b).transpose();
    });
    tbb::parallel_for(size_t(0), tiles.size(), [&](size_t t) {
        const Index a0 = tiles[t].first * kBlock, b0 = tiles[t].second * kBlock;
        const Index na = std::min(kBlock, n - a0), nb = std::min(kBlock, n - b0);
        Eigen::MatrixXd tile = partial[t * size_t(pieces)];
        for (Index piece = 1; piece < pieces; ++piece) tile += partial[t * size_t(pieces) + piece];
        gram.block(a0, b0, na, nb) = tile;
        gram.block(b0, a0, nb, na) = tile.transpose();
    });
    return gram;
}

PcaChoice choosePcaMethod(long rows, long cols, int wanted, PcaMethod asked, int dense_limit,
                          bool warm_usable) {
    const long dim = std::min(rows, cols);
    PcaMethod method = asked == PcaMethod::WarmStart ? PcaMethod::Auto : asked;
    // A warm start replaces the matrix-free solver and, below dense_limit, the dense one where
    // that costs more: a step is a block of vectors' worth of one pass over X, the Gram
    // matrix min(P, D) vectors' worth (traced stones' 256-pixel level, Y: 24 against 256).
    if (method == PcaMethod::Auto && warm_usable &&
        (dim > dense_limit || kWarmStartDenseRatio * warmStartBlock(wanted, dim) <= dim))
        method = PcaMethod::WarmStart;
    if (method == PcaMethod::Auto)
        method = dim <= dense_limit || 2 * long(wanted) + 1 > dim ? PcaMethod::Dense
                 : rows <= cols                                   ? PcaMethod::BlockLanczos
                                                                  : PcaMethod::MatrixFree;
    if (method == PcaMethod::MatrixFree && warm_usable) method = PcaMethod::WarmStart;
    // Spectra needs nev < dim: the last component of a square problem comes from the dense
    // solver.
    if (method != PcaMethod::Dense && wanted >= dim)
        return {PcaMethod::Dense, "dense: as many components as dimensions"};
    return {method, ""};
}

namespace {

// Runs the chosen solver; false when Spectra did not converge (the caller falls back).
bool solveEigen(const MatrixRef& data, PcaMethod method, int wanted, const PcaOptions& options,
                Eigen::MatrixXd& vectors, Eigen::VectorXd& values, Eigen::MatrixXd& half,
                Eigen::MatrixXd& image, PcaResult& result) {
    const bool pixel_space = data.rows() <= data.cols();
    if (method == PcaMethod::WarmStart) {
        // The previous weights are the pixel-space vectors scaled by their singular values,
        // the previous eigen-ABRDFs the direction-space ones.
        const PcaResult* warm = options.warm_start;
        const Eigen::MatrixXd start = pixel_space ? warm->weights.leftCols(wanted).cast<double>()
                                                  : warm->eigen.leftCols(wanted).cast<double>();
        warmStartEigen(data, start, options, vectors, values, half, image, result.matrix_products,
                       result.warm_steps);
        result.data_passes = 1 + result.warm_steps;  // the start's product, then one per step
        return true;
    }
    if (method == PcaMethod::BlockLanczos) {
        return blockLanczos(data, wanted, options.tolerance, vectors, values, half, image,
                            result.matrix_products, result.data_passes);
    }
    if (method == PcaMethod::MatrixFree && pixel_space) {
        PixelSpaceOperator op(data);
        return runSpectra(op, wanted, options.tolerance, vectors, values, result.matrix_products);
    }
    if (method == PcaMethod::MatrixFree) {
        DirectionSpaceOperator op(data);
        return runSpectra(op, wanted, options.tolerance, vectors, values, result.matrix_products);
    }
    if (method == PcaMethod::GramSpectra) {
        const Eigen::MatrixXd gram = gramMatrix(data);
        GramOperator op(gram);
        return runSpectra(op, wanted, options.tolerance, vectors, values, result.matrix_products);
    }
    return false;  // Dense: the caller's fallback is the dense solver
}

// Eigen-ABRDFs and weights of the `kept` leading eigenpairs. From pixel-space eigenvectors
// u_j, e_j is X^T u_j normalised; in direction space the eigenvectors are the eigen-ABRDFs.
// Re-orthonormalised in double so that the weights are exact projections (thesis eq. 3.10).
// Where the block solvers give A U (`image`) beside H = X^T U, the weights need no pass over
// X: H = E R (the re-orthonormalisation) makes W = X E = X H R^-1 = (A U) R^-1.
void storeBasis(const MatrixRef& data, const Eigen::MatrixXd& vectors, const Eigen::MatrixXd& half,
                const Eigen::MatrixXd& image, int kept, PcaResult& result) {
    const Index p = data.rows(), d = data.cols();
    const bool pixel_space = p <= d;
    Eigen::MatrixXd basis;
    if (pixel_space && half.cols() > 0) {
        basis = half.leftCols(kept);
    } else if (pixel_space) {
        const Eigen::MatrixXf u = vectors.leftCols(kept).cast<float>();
        Eigen::MatrixXf e(d, kept);
        tbb::parallel_for(0, kPieces, [&](int piece) {
            const Index b = pieceBegin(d, piece), n = pieceBegin(d, piece + 1) - b;
            e.middleRows(b, n).noalias() = data.middleCols(b, n).transpose() * u;
        });
        basis = e.cast<double>();
    } else {
        basis = vectors.leftCols(kept);
    }
    const Eigen::MatrixXd e = orthonormalize(basis);
    result.eigen = e.cast<float>();
    if (pixel_space && half.cols() >= kept && image.cols() >= kept) {
        const Eigen::MatrixXd r = e.transpose() * basis;  // upper triangular to rounding
        result.weights = r.triangularView<Eigen::Upper>()
                             .solve<Eigen::OnTheRight>(image.leftCols(kept))
                             .cast<float>();
        return;
    }
    result.weights.resize(p, kept);
    tbb::parallel_for(0, kPieces, [&](int piece) {
        const Index b = pieceBegin(p, piece), n = pieceBegin(p, piece + 1) - b;
        if (n > 0) result.weights.middleRows(b, n).noalias() = data.middleRows(b, n) * result.eigen;
    });
}

}  // namespace

PcaResult truncatedPca(const MatrixRef& data, const PcaOptions& options) {
    Timer timer;
    PcaResult result;
    const Index p = data.rows(), d = data.cols();
    result.eigen.resize(d, 0);
    result.weights.resize(p, 0);
    result.eigenvalues.resize(0);
    result.energy = p > 0 && d > 0 ? sumOfSquares(data) : 0.0;
    const Index dim = std::min(p, d);
    const int wanted = int(std::min<Index>(std::max(options.components, 0), dim));
    if (wanted == 0 ||
        !(result.energy > double(p) * double(d) * kPcaVarianceFloor * kPcaVarianceFloor)) {
        if (wanted > 0) result.note = "no variance";
        result.seconds = timer.seconds();
        return result;
    }
    // A warm start needs the previous result's shape and room for span[Q, Y] (2 n + 1 <= dim).
    const PcaResult* warm = options.warm_start;
    const bool warm_usable = warm && warm->components() >= wanted && warm->eigen.rows() == d &&
                             warm->weights.rows() == p && 2 * Index(wanted) + 1 <= dim;
    const PcaChoice choice =
        choosePcaMethod(long(p), long(d), wanted, options.method, options.dense_limit, warm_usable);
    PcaMethod method = choice.method;
    result.note = choice.note;

    // half: X^T U of pixel-space vectors, image: A U, when a solver has them
    Eigen::MatrixXd vectors, half, image;
    Eigen::VectorXd values;
    const bool solved =
        solveEigen(data, method, wanted, options, vectors, values, half, image, result);
    if (!solved) {
        if (method != PcaMethod::Dense) {
            result.note = "Spectra did not converge; dense solver used";
            logVerbose("pca: " + result.note);
        }
        half.resize(0, 0);  // nothing of a solver that gave up is used
        image.resize(0, 0);
        denseEigen(gramMatrix(data), wanted, vectors, values);
        method = PcaMethod::Dense;
    }
    result.method = method;
    if (method != PcaMethod::WarmStart && method != PcaMethod::BlockLanczos)
        result.data_passes = result.matrix_products;

    // Drop numerical-noise components (rank-deficient data): the rest are the rank.
    const double largest = values.size() > 0 ? values[0] : 0.0;
    int kept = 0;
    while (kept < values.size() && values[kept] > 0.0 && values[kept] > kPcaRankTolerance * largest)
        ++kept;
    if (kept > 0) {
        storeBasis(data, vectors, half, image, kept, result);
        result.eigenvalues = values.head(kept);
    }
    result.seconds = timer.seconds();
    return result;
}

}  // namespace btf
