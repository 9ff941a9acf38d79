// Spectra's truncated PCA against Eigen's dense SelfAdjointEigenSolver on the same level-0
// matrix, in one run, at equal reconstruction error. Also
// times the two Spectra operators (matrix-free and explicit Gram) that synth/pca.cpp chooses
// between.
//
//   bench-pca [--raw RAW.exr | --resolution R] [--level K] [--components N]
//             [--channel 0|1|2] [--tolerance T] [--skip-dense] [--kernels]
//
// The data is level K (default 0, the finest Laplacian level; border "average") of a raw BTF file
// (btf-synth --raw-out), or else of a procedural shaded surface BTF (synth/synthetic_btf.h:
// parallax, shadowing, empty block corners), R x R pixels by 81 x 81 images, in channel Y
// unless told otherwise. --tolerance is Spectra's (default that of synth/pca.h).
// --kernels times instead the block product X X^T V (synth/block_product.h) on that matrix
// with every code path this CPU has, one thread, in the solvers' chunks and block sizes.
#include "synth/pca.h"
#include "core/log.h"
#include "synth/block_product.h"
#include "synth/level_matrix.h"
#include "synth/raw_io.h"
#include "synth/synthetic_btf.h"

#include <Eigen/Dense>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <string>

using namespace btf;

namespace {

// Squared reconstruction error ||X - W E^T||^2, block by block.
double residual(const Eigen::MatrixXf& x, const PcaResult& pca) {
    double sum = 0.0;
    const Eigen::Index block = 256;
    for (Eigen::Index j = 0; j < x.cols(); j += block) {
        const Eigen::Index n = std::min(block, x.cols() - j);
        Eigen::MatrixXf r = x.middleCols(j, n);
        if (pca.components() > 0)
            r.noalias() -= pca.weights * pca.eigen.middleRows(j, n).transpose();
        sum += r.cast<double>().squaredNorm();
    }
    return sum;
}

// Largest principal angle (radians) between the column spaces of two orthonormal bases.
double largestPrincipalAngle(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
    // sin of the largest angle = norm of the part of b outside span(a) (both orthonormal).
    // The sine form is accurate for small angles, where acos of the cosines is not.
    const Eigen::MatrixXd ad = a.cast<double>(), bd = b.cast<double>();
    const Eigen::MatrixXd outside = bd - ad * (ad.transpose() * bd);
    const double sine = Eigen::JacobiSVD<Eigen::MatrixXd>(outside).singularValues()(0);
    return std::asin(std::min(1.0, sine));
}

struct Options {
    int resolution = 64, components = 16, channel = 0, level = 0;
    bool skip_dense = false, kernels = false;
    std::string raw_file;
    double tolerance = PcaOptions{}.tolerance;
};

// The flags, or nullopt after printing the usage line.
std::optional<Options> parseOptions(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--resolution" && i + 1 < argc)
            o.resolution = std::atoi(argv[++i]);
        else if (arg == "--components" && i + 1 < argc)
            o.components = std::atoi(argv[++i]);
        else if (arg == "--channel" && i + 1 < argc)
            o.channel = std::atoi(argv[++i]);
        else if (arg == "--kernels")
            o.kernels = true;
        else if (arg == "--skip-dense")
            o.skip_dense = true;
        else if (arg == "--level" && i + 1 < argc)
            o.level = std::atoi(argv[++i]);
        else if (arg == "--raw" && i + 1 < argc)
            o.raw_file = argv[++i];
        else if (arg == "--tolerance" && i + 1 < argc)
            o.tolerance = std::atof(argv[++i]);
        else {
            std::fprintf(stderr,
                         "usage: bench-pca [--raw RAW.exr | --resolution R] "
                         "[--level K] [--components N] [--channel 0|1|2] [--tolerance T] "
                         "[--skip-dense] [--kernels]\n");
            return std::nullopt;
        }
    }
    return o;
}

// The level's matrix of the one channel asked for, or nullopt after naming a level the
// pyramid does not have.
std::optional<Eigen::MatrixXf> levelMatrix(const Options& o) {
    Timer timer;
    const RawBtf raw =
        o.raw_file.empty() ? syntheticSurfaceBtf(o.resolution, 0.15f, 7) : readRawBtf(o.raw_file);
    const PyramidShape shape = pyramidShape(raw.resolution);
    const std::vector<float> coverage = viewCoveragePyramids(raw, shape);
    std::vector<std::array<Eigen::MatrixXf, 3>> matrices;
    std::array<bool, 3> channels{false, false, false};
    channels[o.channel] = true;
    if (o.level < 0 || o.level >= shape.levels()) {
        std::fprintf(stderr, "bench-pca: --level %d: the pyramid has levels 0..%d\n", o.level,
                     shape.levels() - 1);
        return std::nullopt;
    }
    buildLevelMatrices(raw, shape, coverage, BorderMode::Average, o.level, o.level, channels,
                       matrices);
    Eigen::MatrixXf x = std::move(matrices[0][o.channel]);  // the one level built
    std::printf(
        "level-%d matrix: %ld pixels x %ld images (channel %d) of %s, built in %.2f s; "
        "Spectra tolerance %g\n",
        o.level, long(x.rows()), long(x.cols()), o.channel,
        o.raw_file.empty() ? "a synthetic BTF" : o.raw_file.c_str(), timer.seconds(), o.tolerance);
    return x;
}

struct Run {
    const char* name;
    PcaResult result;
    double error;
};

// One PCA per method (Spectra's matrix-free Lanczos, the block Lanczos, Gram with Spectra,
// then dense unless skipped), each printed as it finishes.
std::vector<Run> runMethods(const Eigen::MatrixXf& x, const Options& o, double energy) {
    std::vector<Run> runs;
    for (PcaMethod method : {PcaMethod::MatrixFree, PcaMethod::BlockLanczos, PcaMethod::GramSpectra,
                             PcaMethod::Dense}) {
        if (method == PcaMethod::Dense && o.skip_dense) continue;
        PcaOptions options;
        options.components = o.components;
        options.method = method;
        options.tolerance = o.tolerance;
        PcaResult result = truncatedPca(x, options);
        const double error = residual(x, result);
        std::printf(
            "%-13s %8.3f s  %4d components  %5ld products  %4ld passes  relative error %.9f\n",
            pcaMethodName(result.method), result.seconds, result.components(),
            result.matrix_products, result.data_passes, error / energy);
        runs.push_back({pcaMethodName(method), std::move(result), error});
    }
    return runs;
}

// The dense solver against the matrix-free one: time with and without forming the Gram
// matrix, reconstruction error and the angle between the two bases.
void compareWithDense(const Eigen::MatrixXf& x, const Run& spectra, const Run& dense,
                      double energy) {
    Timer gram_timer;
    const Eigen::MatrixXd gram = gramMatrix(x);
    const double gram_seconds = gram_timer.seconds();
    std::printf(
        "dense / matrix-free time: %.1fx faster (issue target at level 0: >= 20x); without "
        "forming "
        "the Gram matrix (%.2f s, double) the dense solver alone is %.1fx slower\n",
        dense.result.seconds / spectra.result.seconds, gram_seconds,
        (dense.result.seconds - gram_seconds) / spectra.result.seconds);
    std::printf(
        "reconstruction error: matrix-free %.9g, dense %.9g (relative difference "
        "%.2e)\n",
        spectra.error / energy, dense.error / energy, (spectra.error - dense.error) / dense.error);
    std::printf("largest principal angle matrix-free vs dense: %.3e rad\n",
                largestPrincipalAngle(spectra.result.eigen, dense.result.eigen));
}

// Seconds of one whole product X X^T V with the code path `isa`, the best of `repeats`, in
// the chunks of columns the solvers take (synth/pca.cpp: 8 for b <= 8, else 32); the result
// for comparing the paths (they agree bit for bit: tests/synth/block_product_test.cpp).
double productSeconds(const Eigen::MatrixXf& x, const Eigen::MatrixXd& v, const char* isa,
                      int repeats, Eigen::MatrixXd& part) {
    const Eigen::Index step = v.cols() <= 8 ? 8 : 32;
    Eigen::MatrixXd half(x.cols(), v.cols());
    double best = 1e300;
    for (int r = 0; r < repeats; ++r) {
        part.setZero(x.rows(), v.cols());
        Timer timer;
        for (Eigen::Index first = 0; first < x.cols(); first += step) {
            BlockProductArgs a;
            a.x = x.data();
            a.rows = x.rows();
            a.stride = x.rows();
            a.first = first;
            a.count = std::min(step, x.cols() - first);
            a.v = v.data();
            a.b = v.cols();
            a.half = half.data();
            a.half_rows = half.rows();
            a.part = part.data();
            if (!blockProductWith(isa, a)) return -1.0;
        }
        best = std::min(best, timer.seconds());
    }
    return best;
}

// Every code path's time per product at the block solvers' block sizes, against the path
// blockProduct picks on this CPU.
void timeKernels(const Eigen::MatrixXf& x) {
    std::printf("block product X X^T V, one thread; blockProduct runs \"%s\" here\n",
                blockProductIsa());
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    for (int b : {4, 24}) {
        const Eigen::MatrixXd v =
            Eigen::MatrixXd::NullaryExpr(x.rows(), b, [&] { return normal(rng); });
        Eigen::MatrixXd reference;
        const double chosen = productSeconds(x, v, blockProductIsa(), 5, reference);
        for (const char* isa : {"avx512f", "avx2", "baseline"}) {
            Eigen::MatrixXd part;
            const double seconds = productSeconds(x, v, isa, 5, part);
            if (seconds < 0.0) {
                std::printf("  b = %2d  %-8s  not on this CPU or build\n", b, isa);
                continue;
            }
            std::printf("  b = %2d  %-8s  %8.2f ms  %.2fx the chosen path's time%s\n", b, isa,
                        1e3 * seconds, seconds / chosen,
                        part == reference ? "" : "  (RESULT DIFFERS)");
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    const std::optional<Options> options = parseOptions(argc, argv);
    if (!options) return 2;
    setLogLevel(LogLevel::Quiet);
    const std::optional<Eigen::MatrixXf> x = levelMatrix(*options);
    if (!x) return 2;
    if (options->kernels) {
        timeKernels(*x);
        return 0;
    }
    const double energy = x->cast<double>().squaredNorm();
    const std::vector<Run> runs = runMethods(*x, *options, energy);
    std::printf(
        "block-lanczos / matrix-free time: %.2fx faster; largest principal angle between "
        "them %.3e rad\n",
        runs[0].result.seconds / runs[1].result.seconds,
        largestPrincipalAngle(runs[0].result.eigen, runs[1].result.eigen));
    std::printf("matrix-free / gram-spectra time: %.2fx faster\n",
                runs[2].result.seconds / runs[0].result.seconds);
    if (runs.size() == 4) compareWithDense(*x, runs[0], runs[3], energy);
    return 0;
}
