#include "synth/compress.h"

#include "core/error.h"
#include "core/limits.h"
#include "core/log.h"
#include "core/names.h"
#include "core/ycbcr.h"
#include "synth/level_matrix.h"
#include "synth/mean_fit.h"
#include "synth/pca.h"
#include "synth/pyramid.h"

#include <malloc.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>
#include <string>

namespace btf {
namespace {

struct Context {
    const PyramidShape& shape;
    const std::vector<float>& coverage;  // true coverage pyramids of all views
    BorderMode border;
    int views;  // n: the direction set's count; level matrices have n x n columns
    const CoverageFit& fit;
    bool level_errors;  // measure each level's residual (stats only: the package needs none)
    // Coverage of level k in view v (s_k^2 values).
    const float* cover(int view, int level) const {
        return &coverage[size_t(view) * shape.total + shape.offset(level)];
    }
};

void validate(const RawBtf& raw, const BtfSettings& settings) {
    const int r = raw.resolution;
    if (r < 1) throw Error("raw BTF: resolution " + std::to_string(r) + " is not positive");
    const size_t pixels = size_t(r) * r, views = size_t(raw.count());
    if (raw.rgb.size() != views * views * pixels * 3)
        throw Error("raw BTF: " + std::to_string(raw.rgb.size()) + " RGB values, expected " +
                    std::to_string(views * views * pixels * 3) + " for resolution " +
                    std::to_string(r));
    if (raw.mask.size() != views * pixels)
        throw Error("raw BTF: " + std::to_string(raw.mask.size()) + " mask values, expected " +
                    std::to_string(views * pixels));
    for (size_t i = 0; i < raw.mask.size(); ++i)
        if (!(raw.mask[i] >= 0.0f && raw.mask[i] <= 1.0f))
            throw Error("raw BTF: mask of view " + std::to_string(i / pixels) + " pixel " +
                        std::to_string(i % pixels) + " is " + std::to_string(raw.mask[i]) +
                        ", outside [0, 1]");
    // The settings passed the scene reader's limits (core/limits.h).
    for (int c = 0; c < 3; ++c) assert(kComponents.admits(settings.components[c]));
    assert(settings.border != BorderMode::Impute || kImputePasses.admits(settings.impute_passes));
    (void)settings;  // only the assertions read it
}

// Centres the Gaussian level's matrix on its mean ABRDF and stores mu in mean[j * 3 + c].
void centreOnMean(Eigen::MatrixXf& x, const Context& ctx, int level, int channel,
                  std::vector<float>& mean) {
    const Eigen::Index p = x.rows();
    tbb::parallel_for(0, int(x.cols()), [&](int j) {
        const float* w = ctx.cover(j / ctx.views, level);
        double sum = 0.0, weight = 0.0;
        for (Eigen::Index i = 0; i < p; ++i) {
            // Border none treats the image as it is, black border included.
            const double wi = ctx.border == BorderMode::None ? 1.0 : double(w[i]);
            sum += wi * x(i, j);
            weight += wi;
        }
        // A view with nothing covered has no mean colour; 0 keeps it finite.
        const float mu = weight > 0.0 ? float(sum / weight) : 0.0f;
        x.col(j).array() -= mu;
        mean[size_t(j) * 3 + channel] = mu;
    });
}

// The reconstruction W E^T of the images of one view (n columns), P x n.
Eigen::MatrixXf viewReconstruction(const PcaResult& pca, Eigen::Index rows, int view, int views) {
    if (pca.components() == 0) return Eigen::MatrixXf::Zero(rows, views);
    return pca.weights * pca.eigen.middleRows(Eigen::Index(view) * views, views).transpose();
}

// The entries of a level matrix that the PCA weights below 1 (see compress.h, "Coverage
// weighting"), per view (coverage is the same for the view's 81 lights): partly covered
// texels with their coverage, and with border impute the empty ones with weight 0. Their
// original values are kept so that the fit can blend them and put them back.
struct WeightedEntries {
    struct View {
        std::vector<Eigen::Index> rows;
        std::vector<float> weights;
        Eigen::MatrixXf data;  // rows x 81: the matrix's values before the first pass
    };
    std::vector<View> views;
    bool empty() const {
        for (const View& v : views)
            if (!v.rows.empty()) return false;
        return true;
    }
};

// Rows `rows` of columns [first, first + count) of x as a rows.size() x count matrix, read
// column by column: x is column-major, so a row of it steps a whole column per entry.
Eigen::MatrixXf gatherRows(const Eigen::MatrixXf& x, const std::vector<Eigen::Index>& rows,
                           Eigen::Index first, Eigen::Index count) {
    Eigen::MatrixXf out(Eigen::Index(rows.size()), count);
    for (Eigen::Index l = 0; l < count; ++l) {
        const float* column = x.col(first + l).data();
        float* to = out.col(l).data();
        for (size_t r = 0; r < rows.size(); ++r) to[r] = column[rows[r]];
    }
    return out;
}

// The inverse: rows `rows` of those columns of x set to `values`, column by column.
void scatterRows(const Eigen::MatrixXf& values, const std::vector<Eigen::Index>& rows,
                 Eigen::Index first, Eigen::MatrixXf& x) {
    for (Eigen::Index l = 0; l < values.cols(); ++l) {
        float* column = x.col(first + l).data();
        const float* from = values.col(l).data();
        for (size_t r = 0; r < rows.size(); ++r) column[rows[r]] = from[r];
    }
}

WeightedEntries collectWeightedEntries(const Eigen::MatrixXf& x, const Context& ctx, int level,
                                       bool impute) {
    WeightedEntries entries;
    const int views = ctx.views;
    entries.views.resize(size_t(views));
    tbb::parallel_for(0, views, [&](int view) {
        WeightedEntries::View& v = entries.views[size_t(view)];
        const float* cover = ctx.cover(view, level);
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
            // Fully covered texels are plain data; with black / average the border filling
            // of empty ones is data too (the thesis's modes); with impute they count 0.
            if (cover[i] >= 1.0f || (!(cover[i] > 0.0f) && !impute)) continue;
            v.rows.push_back(i);
            v.weights.push_back(cover[i] > 0.0f ? cover[i] : 0.0f);
        }
        v.data = gatherRows(x, v.rows, Eigen::Index(view) * views, views);
    });
    return entries;
}

// The listed entries' part of the fit's objective: sum (x' - W E^T)^2 of the matrix x' the
// PCA saw, and sum c (x - W E^T)^2 of the data (see weightedObjective).
struct EntrySums {
    double seen = 0.0, weighted = 0.0;
};

// One step of the weighted fit (expectation-maximisation for weighted low-rank
// approximation, Srebro and Jaakkola 2003): every listed entry becomes w x + (1 - w) W E^T,
// its data where it is fully trusted and the current fit where it is not at all. Without a
// fit (nullptr), the listed entries get their original values back. Returns the entries'
// sums for the fit it blended in, taken before the entries change.
EntrySums blendWeightedEntries(Eigen::MatrixXf& x, const WeightedEntries& entries,
                               const PcaResult* pca) {
    const int views = int(entries.views.size());
    std::vector<EntrySums> sums(static_cast<size_t>(views));
    tbb::parallel_for(0, views, [&](int view) {
        const WeightedEntries::View& v = entries.views[size_t(view)];
        if (v.rows.empty()) return;
        const Eigen::Index n = Eigen::Index(v.rows.size()), first = Eigen::Index(view) * views;
        Eigen::MatrixXf value = v.data;
        if (pca && pca->components() > 0) {
            Eigen::MatrixXf w(n, pca->components());
            for (Eigen::Index r = 0; r < n; ++r) w.row(r) = pca->weights.row(v.rows[size_t(r)]);
            const Eigen::MatrixXf rec = w * pca->eigen.middleRows(first, views).transpose();
            const Eigen::MatrixXf seen_rows = gatherRows(x, v.rows, first, views);
            EntrySums& e = sums[size_t(view)];
            for (Eigen::Index r = 0; r < n; ++r) {
                const float a = v.weights[size_t(r)];
                const auto seen = seen_rows.row(r);
                e.seen += (seen - rec.row(r)).cast<double>().squaredNorm();
                e.weighted += double(a) * (v.data.row(r) - rec.row(r)).cast<double>().squaredNorm();
                value.row(r) = a * v.data.row(r) + (1.0f - a) * rec.row(r);
            }
        }
        scatterRows(value, v.rows, first, x);
    });
    EntrySums total;
    for (const EntrySums& e : sums) {
        total.seen += e.seen;
        total.weighted += e.weighted;
    }
    return total;
}

// The fit's objective, sum over entries of c (x - W E^T)^2 (compress.h, "Coverage
// weighting"), unnormalised. W = X' E with E orthonormal makes the PCA's own residual
// ||X' - W E^T||^2 = ||X'||^2 - ||W||^2 (X' the matrix it saw); on the fully trusted entries
// X' is the data, so only the listed entries need their terms swapped.
double weightedObjective(const PcaResult& pca, const EntrySums& listed) {
    const double residual = pca.energy - pca.weights.cast<double>().squaredNorm();
    return residual - listed.seen + listed.weighted;
}

// Mean squared residual of x - W E^T over covered entries, plain and coverage-weighted
// (the fit's objective, see compress.h).
struct Residual {
    double mse = 0.0, weighted_mse = 0.0;
};

Residual coveredResidual(const Eigen::MatrixXf& x, const PcaResult& pca, const Context& ctx,
                         int level) {
    const int views = ctx.views;
    std::vector<std::array<double, 4>> sums(size_t(views), {0.0, 0.0, 0.0, 0.0});
    tbb::parallel_for(0, views, [&](int view) {
        const float* cover = ctx.cover(view, level);
        const Eigen::MatrixXf rec = viewReconstruction(pca, x.rows(), view, views);
        std::array<double, 4> s{0.0, 0.0, 0.0, 0.0};  // sum d^2, count, sum c d^2, sum c
        for (int l = 0; l < views; ++l) {
            const auto column = x.col(Eigen::Index(view) * views + l);
            for (Eigen::Index i = 0; i < x.rows(); ++i)
                if (cover[i] > 0.0f) {
                    const double d = double(column[i]) - rec(i, l);
                    s[0] += d * d;
                    s[1] += 1.0;
                    s[2] += double(cover[i]) * d * d;
                    s[3] += double(cover[i]);
                }
        }
        sums[size_t(view)] = s;
    });
    std::array<double, 4> total{0.0, 0.0, 0.0, 0.0};
    for (const auto& s : sums)
        for (int i = 0; i < 4; ++i) total[size_t(i)] += s[size_t(i)];
    // Nothing covered: nothing to get wrong.
    Residual r;
    if (total[1] > 0.0) r.mse = total[0] / total[1];
    if (total[3] > 0.0) r.weighted_mse = total[2] / total[3];
    return r;
}

LevelChannelStats compressLevel(Eigen::MatrixXf& x, int level, int channel, const Context& ctx,
                                const BtfSettings& settings, ChannelBasis& basis,
                                std::vector<float>& mean) {
    Timer timer;
    LevelChannelStats stats;
    stats.level = level;
    stats.channel = channel;
    stats.requested = settings.components[channel];
    if (level + 1 == ctx.shape.levels()) centreOnMean(x, ctx, level, channel, mean);
    // Border none treats the image as it is (unmasked, every entry weight 1): one plain PCA.
    const bool impute = settings.border == BorderMode::Impute;
    WeightedEntries entries;
    if (settings.border != BorderMode::None)
        entries = collectWeightedEntries(x, ctx, level, impute);
    stats.passes = entries.empty() ? 1 : impute ? settings.impute_passes : kCoverageWeightPasses;
    PcaOptions options;
    options.components = settings.components[channel];
    options.tolerance = kLevelPcaTolerance;
    if (!entries.empty() && !impute) {  // impute-N runs its N passes, each refined fully
        stats.passes = ctx.fit.max_passes;
        options.warm_tolerance = ctx.fit.warm_tolerance;
        options.warm_max_steps = ctx.fit.warm_steps;
    }
    PcaResult pca;
    double objective = 0.0;
    for (int pass = 0; pass < stats.passes; ++pass) {
        // Passes 2..N redo the PCA of a matrix that changed only on the weighted entries: they
        // refine the previous pass's subspace (pca.h, "Warm start").
        options.warm_start = pass > 0 ? &pca : nullptr;
        PcaResult next = truncatedPca(x, options);
        pca = std::move(next);
        stats.products += pca.matrix_products;
        // The last pass's fit is the result: no blend, and no objective to compare.
        if (pass + 1 == stats.passes || pca.components() == 0) {
            stats.passes = pass + 1;
            break;
        }
        const double previous = objective;
        objective = weightedObjective(pca, blendWeightedEntries(x, entries, &pca));
        // Black / average stop once a pass gains too little (a cap, not a count, for them).
        if (!impute && pass > 0 && ctx.fit.tolerance >= 0.0 &&
            !(previous - objective > ctx.fit.tolerance * objective)) {
            stats.passes = pass + 1;
            break;
        }
    }
    // The residuals (stats, closed loop) are of the data, not of the blended matrix.
    if (stats.passes > 1) blendWeightedEntries(x, entries, nullptr);
    stats.kept = pca.components();
    stats.energy = pca.energy;
    stats.captured = pca.energy > 0.0 ? pca.eigenvalues.sum() / pca.energy : 1.0;
    if (ctx.level_errors) {
        const Residual residual = coveredResidual(x, pca, ctx, level);
        stats.mse = residual.mse;
        stats.weighted_mse = residual.weighted_mse;
    }
    stats.method = pcaMethodName(pca.method);
    stats.note = pca.note;
    basis.eigen = std::move(pca.eigen);
    basis.weights = std::move(pca.weights);
    stats.seconds = timer.seconds();
    return stats;
}

// Closed-loop Laplacian coding: adds the level-k compression residual x - W E^T,
// nearest-upsampled, to the level-(k - 1) matrix `finer`, on the entries covered there, so
// that level k - 1's PCA encodes G_{k-1} - up(G'_k) (G' the reconstruction from the
// compressed levels) instead of G_{k-1} - up(G_k): the compressed pyramid then reproduces
// each Gaussian level up to that level's own PCA residual, rather than piling up the
// residuals of every coarser level (see compress.h).
void addUpsampledResidual(const Eigen::MatrixXf& x, const ChannelBasis& basis, const Context& ctx,
                          int level, Eigen::MatrixXf& finer) {
    const int s = ctx.shape.sizes[size_t(level)], fine = ctx.shape.sizes[size_t(level) - 1];
    const int views = ctx.views;
    tbb::parallel_for(0, views, [&](int view) {
        const auto block = x.middleCols(Eigen::Index(view) * views, views);
        Eigen::MatrixXf residual = block;
        if (basis.components() > 0)
            residual.noalias() -=
                basis.weights *
                basis.eigen.middleRows(Eigen::Index(view) * views, views).transpose();
        const float* cover = ctx.cover(view, level - 1);
        for (int l = 0; l < views; ++l) {
            auto column = finer.col(Eigen::Index(view) * views + l);
            for (int y = 0; y < fine; ++y)
                for (int xx = 0; xx < fine; ++xx) {
                    const Eigen::Index p = Eigen::Index(y) * fine + xx;
                    // empty entries keep the border filling (they are never reconstructed)
                    if (cover[p] > 0.0f) column[p] += residual(Eigen::Index(y / 2) * s + xx / 2, l);
                }
        }
    });
}

// Channel c of the level-0 reconstruction of `count` consecutive images from `first`:
// (R^2 x count), from levels finest .. L-1, coarse to fine with nearest upsampling.
Eigen::MatrixXf reconstructChannel(const CompressedBtf& btf, int channel, int first, int count,
                                   int finest, const std::vector<float>* mean_override) {
    const int levels = btf.levelCount();
    const std::vector<float>& mean = mean_override ? *mean_override : btf.mean;
    Eigen::MatrixXf acc;
    for (int k = levels - 1; k >= 0; --k) {
        const int s = btf.level_sizes[k];
        const ChannelBasis& b = btf.levels[k][channel];
        Eigen::MatrixXf t = Eigen::MatrixXf::Zero(Eigen::Index(s) * s, count);
        if (k >= finest && b.components() > 0)
            t.noalias() = b.weights * b.eigen.middleRows(first, count).transpose();
        if (k == levels - 1) {
            for (int i = 0; i < count; ++i)
                t.col(i).array() += mean[size_t(first + i) * 3 + channel];
        } else {
            const int t_size = btf.level_sizes[k + 1];
            for (int i = 0; i < count; ++i)
                for (int y = 0; y < s; ++y)
                    for (int x = 0; x < s; ++x)
                        t(Eigen::Index(y) * s + x, i) +=
                            acc(Eigen::Index(y / 2) * t_size + x / 2, i);
        }
        acc = std::move(t);
    }
    return acc;
}

struct ErrorSums {
    std::array<double, 3> ycc{0, 0, 0}, ycc_fit{0, 0, 0}, power{0, 0, 0};
    double rgb = 0.0, rgb_fit = 0.0, count = 0.0;
    ErrorSums& operator+=(const ErrorSums& e) {
        for (int c = 0; c < 3; ++c) {
            ycc[c] += e.ycc[c];
            ycc_fit[c] += e.ycc_fit[c];
            power[c] += e.power[c];
        }
        rgb += e.rgb;
        rgb_fit += e.rgb_fit;
        count += e.count;
        return *this;
    }
};

// The squared errors of one view's images against the raw BTF, covered pixels only.
ErrorSums viewErrors(const RawBtf& raw, const CompressedBtf& btf,
                     const std::vector<float>& fit_table, int view) {
    const size_t pixels = raw.pixelCount();
    const int views = raw.count();
    std::array<Eigen::MatrixXf, 3> rec;
    for (int c = 0; c < 3; ++c)
        rec[c] = reconstructChannel(btf, c, view * views, views, 0, nullptr);
    const float* mask = raw.viewMask(view);
    ErrorSums e;
    for (int l = 0; l < views; ++l) {
        const int j = view * views + l;
        const float* rgb = raw.image(view, l);
        glm::vec3 fit_shift(0.0f);
        if (btf.mean_fit)
            for (int c = 0; c < 3; ++c)
                fit_shift[c] = fit_table[size_t(j) * 3 + c] - btf.mean[size_t(j) * 3 + c];
        for (size_t p = 0; p < pixels; ++p) {
            if (!(mask[p] > 0.0f)) continue;
            const glm::vec3 ref(rgb[3 * p], rgb[3 * p + 1], rgb[3 * p + 2]);
            const glm::vec3 ref_ycc = rgbToYCbCr(ref);
            const glm::vec3 ycc(rec[0](Eigen::Index(p), l), rec[1](Eigen::Index(p), l),
                                rec[2](Eigen::Index(p), l));
            const glm::vec3 d_ycc = ycc - ref_ycc, d_rgb = ycbcrToRgb(ycc) - ref;
            for (int c = 0; c < 3; ++c) {
                e.ycc[c] += double(d_ycc[c]) * d_ycc[c];
                e.power[c] += double(ref_ycc[c]) * ref_ycc[c];
            }
            e.rgb += double(glm::dot(d_rgb, d_rgb));
            if (btf.mean_fit) {
                const glm::vec3 ycc_fit = ycc + fit_shift;
                const glm::vec3 f_ycc = ycc_fit - ref_ycc, f_rgb = ycbcrToRgb(ycc_fit) - ref;
                for (int c = 0; c < 3; ++c) e.ycc_fit[c] += double(f_ycc[c]) * f_ycc[c];
                e.rgb_fit += double(glm::dot(f_rgb, f_rgb));
            }
            e.count += 1.0;
        }
    }
    return e;
}

void measureErrors(const RawBtf& raw, const CompressedBtf& btf, CompressStats& stats) {
    const size_t pixels = raw.pixelCount();
    std::vector<float> fit_table;
    if (btf.mean_fit) fit_table = evalMeanFitTable(*btf.mean_fit, btf.directions);
    std::vector<ErrorSums> partial(size_t(raw.count()));
    tbb::parallel_for(0, raw.count(),
                      [&](int view) { partial[view] = viewErrors(raw, btf, fit_table, view); });
    ErrorSums total;
    for (const ErrorSums& e : partial) total += e;
    // No covered pixel at all: nothing to get wrong, the errors are 0.
    const double n = std::max(total.count, 1.0);
    for (int c = 0; c < 3; ++c) {
        stats.image_mse[c] = total.ycc[c] / n;
        stats.image_mean_square[c] = total.power[c] / n;
    }
    stats.rgb_mse = total.rgb / (3.0 * n);
    if (btf.mean_fit) {
        std::array<double, 3> fitted{};
        for (int c = 0; c < 3; ++c) fitted[c] = total.ycc_fit[c] / n;
        stats.image_mse_fitted = fitted;
        stats.rgb_mse_fitted = total.rgb_fit / (3.0 * n);
    }
    stats.covered_fraction =
        total.count / (double(raw.count()) * double(raw.count()) * double(pixels));
}

}  // namespace

std::array<int, 3> CompressedBtf::componentSlots() const {
    std::array<int, 3> slots{0, 0, 0};
    for (const auto& level : levels)
        for (int c = 0; c < 3; ++c) slots[c] = std::max(slots[c], level[c].components());
    return slots;
}

namespace {

// One channel's closed loop (compressBtf): coarse to fine, each level's residual into the next
// finer level's matrix before that one is compressed.
struct ChannelLoop {
    const RawBtf& raw;
    const Context& ctx;
    const BtfSettings& settings;
    CompressedBtf& out;
    std::vector<LevelChannelStats>& level_stats;
    Progress& progress;
    double& seconds_filter;
    double& seconds_pca;
    int c;
    ConsumedRaw* consumed;  // the raw BTF's RGB taken over, or null: raw stays whole

    std::vector<std::array<Eigen::MatrixXf, 3>> build(int first, int last) {  // [k - first][c]
        Timer timer;
        std::array<bool, 3> channels{false, false, false};
        channels[size_t(c)] = true;
        std::vector<std::array<Eigen::MatrixXf, 3>> matrices;
        if (consumed)
            consumed->buildLevels(ctx.shape, ctx.coverage, settings.border, first, last, matrices);
        else
            buildLevelMatrices(raw, ctx.shape, ctx.coverage, settings.border, first, last, channels,
                               matrices);
        seconds_filter += timer.seconds();
        logVerbose("compress: levels " + std::to_string(first) + "-" + std::to_string(last) + " " +
                   kChannelNames[size_t(c)] + " filtered in " + std::to_string(timer.seconds()) +
                   " s");
        return matrices;
    }

    // Level 0's matrix, in the consumed raw BTF's memory where there is one.
    Eigen::MatrixXf level0() {
        if (!consumed) return std::move(build(0, 0)[0][size_t(c)]);  // build() logs
        Timer timer;
        Eigen::MatrixXf x = consumed->takeLevel0(ctx.shape, ctx.coverage, settings.border);
        seconds_filter += timer.seconds();
        logVerbose(std::string("compress: level 0 ") + kChannelNames[size_t(c)] + " filtered in " +
                   std::to_string(timer.seconds()) + " s");
        return x;
    }

    void compress(Eigen::MatrixXf& x, int k) {
        Timer timer;
        const LevelChannelStats& st = level_stats[size_t(k) * 3 + c] =
            compressLevel(x, k, c, ctx, settings, out.levels[size_t(k)][c], out.mean);
        seconds_pca += timer.seconds();
        logVerbose("compress: level " + std::to_string(k) + " " + kChannelNames[size_t(c)] + ": " +
                   std::to_string(timer.seconds()) + " s, " + st.method + ", " +
                   std::to_string(st.passes) + " passes, " + std::to_string(st.products) +
                   " products");
        progress.advance();
    }

    // Level k's residual into the finer matrix; then level k is done and its matrix goes.
    void carry(Eigen::MatrixXf& x, int k, Eigen::MatrixXf& finer) {
        Timer timer;
        addUpsampledResidual(x, out.levels[size_t(k)][c], ctx, k, finer);
        x.resize(0, 0);
        seconds_pca += timer.seconds();
    }

    // Levels 1..L-1 (a third of level 0's size together) are built and compressed first;
    // level 0, most of the memory, is built only then, so that it is never alive beside the
    // coarser matrices and their PCA workspaces: only level 1's matrix waits for it, to hand
    // over its residual. (Building in two pieces filters every image twice, a small cost
    // beside the PCA.)
    void run() {
        const int levels = out.levelCount();
        Eigen::MatrixXf level1;  // waits for level 0's matrix
        if (levels > 1) {
            std::vector<std::array<Eigen::MatrixXf, 3>> coarse = build(1, levels - 1);
            for (int k = levels - 1; k >= 1; --k) {
                Eigen::MatrixXf& x = coarse[size_t(k) - 1][c];
                compress(x, k);
                if (k > 1) carry(x, k, coarse[size_t(k) - 2][c]);
            }
            level1 = std::move(coarse[0][c]);
        }
        // The coarse levels' PCA workspaces went back to the allocator's per-thread arenas,
        // which keep them: hand them back before the largest matrix.
        malloc_trim(0);
        Eigen::MatrixXf x0 = level0();
        if (levels > 1) carry(level1, 1, x0);
        compress(x0, 0);
    }
};

// The settings' part of the result, with empty levels and mean.
CompressedBtf emptyCompressed(const RawBtf& raw, const BtfSettings& settings) {
    CompressedBtf out;
    out.resolution = raw.resolution;
    out.level_sizes = pyramidLevelSizes(raw.resolution);
    out.requested_components = settings.components;
    out.border = settings.border;
    out.impute_passes = settings.border == BorderMode::Impute ? settings.impute_passes : 0;
    out.mean_mode = settings.mean;
    out.directions = raw.directions;
    out.levels.resize(size_t(out.levelCount()));
    out.mean.assign(size_t(raw.count()) * size_t(raw.count()) * 3, 0.0f);
    return out;
}

// compressBtf, or with `consume` (the same object as raw) compressConsumingRaw: its RGB is
// taken over after the checks, and the error pass, which needs it, is left out.
CompressedBtf compressFlow(const RawBtf& raw, const BtfSettings& settings, CompressStats* stats,
                           const CoverageFit& coverage_fit, RawBtf* consume) {
    Timer total;
    validate(raw, settings);
    CompressedBtf out = emptyCompressed(raw, settings);
    const int levels = out.levelCount();

    const PyramidShape shape = pyramidShape(raw.resolution);
    Timer filter_timer;
    const std::vector<float> coverage = viewCoveragePyramids(raw, shape);
    double seconds_filter = filter_timer.seconds(), seconds_pca = 0.0;
    const Context ctx{shape,       coverage,     settings.border,
                      raw.count(), coverage_fit, stats != nullptr};
    std::vector<LevelChannelStats> level_stats(size_t(levels) * 3);
    Progress progress("compress", size_t(levels) * 3);
    std::optional<ConsumedRaw> consumed;
    if (consume) consumed.emplace(*consume);
    ConsumedRaw* taken = consumed ? &*consumed : nullptr;
    // One channel at a time (closed loop; see compress.h, "Memory" and "Closed loop"), the
    // coarser matrix freed as soon as its residual is handed over.
    for (int c = 0; c < 3; ++c)
        ChannelLoop{raw,         ctx, settings, out, level_stats, progress, seconds_filter,
                    seconds_pca, c,   taken}
            .run();
    progress.finish();

    MeanFitResult fit;
    if (settings.mean == MeanMode::Fit) {
        fit = fitMean(out.mean, out.directions);
        out.mean_fit = fit.fit;
    }
    if (!stats) return out;
    *stats = CompressStats{};
    stats->levels = level_stats;
    stats->seconds_filter = seconds_filter;
    stats->seconds_pca = seconds_pca;
    if (out.mean_fit) {
        stats->fit_mse = fit.mse;
        stats->fit_status = fit.status;
        stats->fit_evaluations = fit.evaluations;
        stats->seconds_fit = fit.seconds;
    }
    Timer error_timer;
    if (!consumed) measureErrors(raw, out, *stats);
    stats->seconds_error = error_timer.seconds();
    stats->seconds_total = total.seconds();
    return out;
}

}  // namespace

CompressedBtf compressBtf(const RawBtf& raw, const BtfSettings& settings, CompressStats* stats,
                          const CoverageFit& coverage_fit) {
    return compressFlow(raw, settings, stats, coverage_fit, nullptr);
}

CompressedBtf compressConsumingRaw(RawBtf& raw, const BtfSettings& settings, CompressStats* stats,
                                   const CoverageFit& coverage_fit) {
    return compressFlow(raw, settings, stats, coverage_fit, &raw);
}

void reconstructYCbCr(const CompressedBtf& btf, int view, int light, float* out, int finest_level,
                      bool fitted_mean) {
    const int views = btf.directions.count();
    if (view < 0 || view >= views || light < 0 || light >= views)
        throw Error("reconstructYCbCr: view/light index out of range");
    if (fitted_mean && !btf.mean_fit) throw Error("reconstructYCbCr: the BTF has no fitted mean");
    std::vector<float> fit_table;
    if (fitted_mean) fit_table = evalMeanFitTable(*btf.mean_fit, btf.directions);
    const int j = view * views + light;
    const size_t pixels = size_t(btf.resolution) * btf.resolution;
    for (int c = 0; c < 3; ++c) {
        const Eigen::MatrixXf rec =
            reconstructChannel(btf, c, j, 1, finest_level, fitted_mean ? &fit_table : nullptr);
        for (size_t p = 0; p < pixels; ++p) out[p * 3 + c] = rec(Eigen::Index(p), 0);
    }
}

nlohmann::json CompressStats::toJson() const {
    nlohmann::json j;
    nlohmann::json list = nlohmann::json::array();
    for (const LevelChannelStats& s : levels)
        list.push_back({{"level", s.level},
                        {"channel", kChannelNames[s.channel]},
                        {"requested", s.requested},
                        {"kept", s.kept},
                        {"energy", s.energy},
                        {"captured", s.captured},
                        {"mse", s.mse},
                        {"weighted_mse", s.weighted_mse},
                        {"seconds", s.seconds},
                        {"method", s.method},
                        {"products", s.products},
                        {"passes", s.passes},
                        {"note", s.note}});
    j["levels"] = list;
    const auto channels = [](const std::array<double, 3>& v) {
        return nlohmann::json{{"Y", v[0]}, {"Cb", v[1]}, {"Cr", v[2]}};
    };
    j["image_mse"] = channels(image_mse);
    j["image_mean_square"] = channels(image_mean_square);
    j["rgb_mse"] = rgb_mse;
    if (image_mse_fitted) j["image_mse_fitted_mean"] = channels(*image_mse_fitted);
    if (rgb_mse_fitted) j["rgb_mse_fitted_mean"] = *rgb_mse_fitted;
    if (fit_mse)
        j["mean_fit"] = {
            {"mse", channels(*fit_mse)}, {"status", fit_status}, {"evaluations", fit_evaluations}};
    j["covered_fraction"] = covered_fraction;
    j["seconds"] = {{"filter", seconds_filter},
                    {"pca", seconds_pca},
                    {"fit", seconds_fit},
                    {"error", seconds_error},
                    {"total", seconds_total}};
    return j;
}

}  // namespace btf
