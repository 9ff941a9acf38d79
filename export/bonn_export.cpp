#include "export/bonn_export.h"

#include "core/error.h"
#include "core/log.h"
#include "synth/pca.h"

#include <Imath/half.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace btf {
namespace {

// X of channel c: one column per (view, light) image, Bonn's row order of U (view L + light).
Eigen::MatrixXf channelMatrix(const ExportSource& source, int c) {
    const int n = source.directionCount();
    const long pixels = long(source.btf.pixelCount());
    Eigen::MatrixXf x(pixels, long(n) * n);
    tbb::parallel_for(0, n * n, [&](int column) {
        const float* image = source.btf.image(column / n, column % n);
        for (long p = 0; p < pixels; ++p) x(p, column) = image[p * 3 + c];
    });
    return x;
}

float stored(float v, int scalar_size) {
    return scalar_size == 2 ? float(Imath::half(v)) : v;
}

// Sum of squares of X - W E^T over every value, in column blocks, summed in a fixed order so
// the result does not depend on the thread count.
double residualSquares(const Eigen::MatrixXf& x, const Eigen::MatrixXf& w,
                       const Eigen::MatrixXf& e) {
    constexpr long kBlock = 256;
    const long blocks = (x.cols() + kBlock - 1) / kBlock;
    std::vector<double> sums(size_t(blocks), 0.0);
    tbb::parallel_for(0L, blocks, [&](long b) {
        const long first = b * kBlock;
        const long count = std::min(kBlock, x.cols() - first);
        const Eigen::MatrixXf r =
            x.middleCols(first, count) - w * e.middleRows(first, count).transpose();
        sums[size_t(b)] = r.cast<double>().squaredNorm();
    });
    return std::accumulate(sums.begin(), sums.end(), 0.0);
}

struct ChannelResult {
    BonnChannel channel;
    double mse = 0.0;
    double mse_from_eigenvalues = 0.0;
};

ChannelResult factorizeChannel(const ExportSource& source, int c,
                               const BonnExportOptions& options) {
    const Eigen::MatrixXf x = channelMatrix(source, c);
    PcaOptions pca;
    pca.components = options.components;
    const PcaResult result = truncatedPca(x, pca);
    // Both public readers take max(1, K) components: a channel without variance stores one
    // zero component rather than none.
    const long k = std::max(1, result.components());
    Eigen::MatrixXf e = Eigen::MatrixXf::Zero(x.cols(), k);  // U: rows x K
    Eigen::MatrixXf w = Eigen::MatrixXf::Zero(x.rows(), k);  // S x V: columns x K
    e.leftCols(result.components()) = result.eigen;
    w.leftCols(result.components()) = result.weights;
    e = e.unaryExpr([&](float v) { return stored(v, options.scalar_size); });
    w = w.unaryExpr([&](float v) { return stored(v, options.scalar_size); });

    ChannelResult out;
    BonnChannel& ch = out.channel;
    ch.name = std::string(1, "RGB"[c]);
    ch.scalar_size = options.scalar_size;
    ch.components = int(k);
    ch.singular.assign(size_t(k), 0.0f);
    for (int j = 0; j < result.components(); ++j)
        ch.singular[size_t(j)] =
            stored(float(std::sqrt(std::max(result.eigenvalues[j], 0.0))), options.scalar_size);
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> er = e, wr = w;
    ch.u.assign(er.data(), er.data() + er.size());
    ch.sxv.assign(wr.data(), wr.data() + wr.size());

    const double values = double(x.rows()) * double(x.cols());
    out.mse = residualSquares(x, w, e) / values;
    out.mse_from_eigenvalues = std::max(result.energy - result.eigenvalues.sum(), 0.0) / values;
    return out;
}

}  // namespace

BonnExport exportBonn(const ExportSource& source, const BonnExportOptions& options) {
    const Timer timer;
    const long rows = long(source.directionCount()) * source.directionCount();
    const long columns = long(source.btf.pixelCount());
    if (options.components < 1 || options.components > std::min(rows, columns))
        throw Error("--components " + std::to_string(options.components) + ": 1 to " +
                    std::to_string(std::min(rows, columns)) + " for this BTF");
    if (options.scalar_size != 2 && options.scalar_size != 4)
        throw Error("Bonn BTF: scalar size " + std::to_string(options.scalar_size) + " (2 or 4)");

    BonnExport out;
    BonnBtf& btf = out.btf;
    btf.measurement_setup = "btf-synth (ray traced, synthesized)";
    btf.width = btf.height = source.resolution();
    for (const ExportDirection& d : source.directions) btf.views.push_back({d.theta, d.phi});
    btf.lights = btf.views;
    Progress progress("factorize", 3);
    for (int c = 0; c < 3; ++c) {
        ChannelResult result = factorizeChannel(source, c, options);
        out.mse[size_t(c)] = result.mse;
        out.mse_from_eigenvalues[size_t(c)] = result.mse_from_eigenvalues;
        out.components[size_t(c)] = result.channel.components;
        btf.channels.push_back(std::move(result.channel));
        progress.advance();
    }
    out.rgb_mse = (out.mse[0] + out.mse[1] + out.mse[2]) / 3.0;
    out.seconds = timer.seconds();
    return out;
}

}  // namespace btf
