#include "synth/mean_fit.h"

#include "core/directions.h"
#include "core/log.h"

#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>

#include <algorithm>
#include <cmath>

namespace btf {
namespace {

// Lower bound on n.h before taking its logarithm: the sets' directions have n.h >= cos(85
// deg), so this only guards the arithmetic.
constexpr double kMinCosHalf = 1e-6;

struct Geometry {
    std::vector<double> n_dot_l, n_dot_h;
};

// n.l and n.h of every (view, light) pair of the set, index view * n + light.
Geometry directionGeometry(const DirectionSet& set) {
    Geometry g;
    const int n = set.count();
    g.n_dot_l.resize(size_t(n) * size_t(n));
    g.n_dot_h.resize(size_t(n) * size_t(n));
    for (int view = 0; view < n; ++view)
        for (int light = 0; light < n; ++light) {
            const glm::vec3 v = set.direction(view).vector(), l = set.direction(light).vector();
            const glm::vec3 sum = l + v;
            const float len = glm::length(sum);
            const float h_z = len > 1e-6f ? sum.z / len : 1.0f;  // as evalMeanFit
            const int j = view * n + light;
            g.n_dot_l[j] = std::clamp(double(l.z), 0.0, 1.0);
            g.n_dot_h[j] = std::clamp(double(h_z), kMinCosHalf, 1.0);
        }
    return g;
}

double shininessOf(double t) {
    // s = exp(t), limited to the documented range so the model stays finite.
    return std::exp(
        std::clamp(t, std::log(double(kMinFitShininess)), std::log(double(kMaxFitShininess))));
}

// Residuals r[c * 6561 + j] = model_c(j) - mean_c(j); parameters x = (ka, kd, ks per
// channel as x[3 * term + c], t = log s).
struct Functor {
    using Scalar = double;
    enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
    using InputType = Eigen::VectorXd;
    using ValueType = Eigen::VectorXd;
    using JacobianType = Eigen::MatrixXd;

    const Geometry& g;
    const std::vector<float>& mean;
    int inputs() const { return 10; }
    int pairs() const { return int(g.n_dot_l.size()); }
    int values() const { return 3 * pairs(); }

    int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& r) const {
        const double s = shininessOf(x[9]);
        const int n_pairs = pairs();
        for (int j = 0; j < n_pairs; ++j) {
            const double lobe = std::pow(g.n_dot_h[j], s);
            for (int c = 0; c < 3; ++c)
                r[c * n_pairs + j] = x[c] + x[3 + c] * g.n_dot_l[j] + x[6 + c] * lobe -
                                     double(mean[size_t(j) * 3 + c]);
        }
        return 0;
    }
    int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jac) const {
        const double s = shininessOf(x[9]);
        // Outside the clamp the shininess does not move with t.
        const bool inside = s > double(kMinFitShininess) && s < double(kMaxFitShininess);
        const int n_pairs = pairs();
        jac.setZero();
        for (int j = 0; j < n_pairs; ++j) {
            const double lobe = std::pow(g.n_dot_h[j], s);
            const double dlobe_dt = inside ? lobe * std::log(g.n_dot_h[j]) * s : 0.0;
            for (int c = 0; c < 3; ++c) {
                const int row = c * n_pairs + j;
                jac(row, c) = 1.0;
                jac(row, 3 + c) = g.n_dot_l[j];
                jac(row, 6 + c) = lobe;
                jac(row, 9) = x[6 + c] * dlobe_dt;
            }
        }
        return 0;
    }
};

// The 9 linear parameters for a fixed shininess by least squares; returns the squared error.
double linearFit(const Geometry& g, const std::vector<float>& mean, double s, double* x) {
    const int n_pairs = int(g.n_dot_l.size());
    Eigen::MatrixXd a(n_pairs, 3);
    Eigen::MatrixXd b(n_pairs, 3);
    for (int j = 0; j < n_pairs; ++j) {
        a(j, 0) = 1.0;
        a(j, 1) = g.n_dot_l[j];
        a(j, 2) = std::pow(g.n_dot_h[j], s);
        for (int c = 0; c < 3; ++c) b(j, c) = mean[size_t(j) * 3 + c];
    }
    // Column-pivoting QR: the lobe column is nearly constant for s near 1 (rank-deficient).
    const Eigen::MatrixXd coef = a.colPivHouseholderQr().solve(b);
    for (int term = 0; term < 3; ++term)
        for (int c = 0; c < 3; ++c) x[3 * term + c] = coef(term, c);
    return (a * coef - b).squaredNorm();
}

const char* statusName(int status) {
    switch (status) {
        case Eigen::LevenbergMarquardtSpace::RelativeReductionTooSmall:
            return "relative reduction";
        case Eigen::LevenbergMarquardtSpace::RelativeErrorTooSmall:
            return "relative error";
        case Eigen::LevenbergMarquardtSpace::RelativeErrorAndReductionTooSmall:
            return "relative error and reduction";
        case Eigen::LevenbergMarquardtSpace::CosinusTooSmall:
            return "orthogonal gradient";
        case Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation:
            return "evaluation limit";
        case Eigen::LevenbergMarquardtSpace::FtolTooSmall:
            return "ftol";
        case Eigen::LevenbergMarquardtSpace::XtolTooSmall:
            return "xtol";
        case Eigen::LevenbergMarquardtSpace::GtolTooSmall:
            return "gtol";
        default:
            return "improper input";
    }
}

}  // namespace

std::vector<float> evalMeanFitTable(const MeanFit& fit, const DirectionSet& set) {
    const int n = set.count();
    std::vector<float> table(size_t(n) * size_t(n) * 3);
    for (int view = 0; view < n; ++view)
        for (int light = 0; light < n; ++light) {
            const glm::vec3 value =
                evalMeanFit(fit, set.direction(light).vector(), set.direction(view).vector());
            for (int c = 0; c < 3; ++c) table[(size_t(view) * n + light) * 3 + c] = value[c];
        }
    return table;
}

MeanFitResult fitMean(const std::vector<float>& mean, const DirectionSet& set) {
    Timer timer;
    const Geometry g = directionGeometry(set);
    const int n_pairs = int(g.n_dot_l.size());

    // Start: the best shininess of a doubling grid, its linear parameters exact.
    Eigen::VectorXd x(10);
    double best = -1.0;
    for (double s = kMinFitShininess; s <= kMaxFitShininess; s *= 2.0) {
        double trial[9];
        const double error = linearFit(g, mean, s, trial);
        if (best < 0.0 || error < best) {
            best = error;
            for (int i = 0; i < 9; ++i) x[i] = trial[i];
            x[9] = std::log(s);
        }
    }

    Functor functor{g, mean};
    Eigen::LevenbergMarquardt<Functor> lm(functor);
    lm.parameters.maxfev = 2000;
    const Eigen::VectorXd start = x;
    const int status = int(lm.minimize(x));
    Eigen::VectorXd r(functor.values()), r_start(functor.values());
    functor(x, r);
    functor(start, r_start);
    // LM only ever accepts steps that lower the error, but a non-finite step would be a bug
    // in the model; the grid start is a valid answer then.
    if (!r.allFinite() || r.squaredNorm() > r_start.squaredNorm()) {
        x = start;
        r = r_start;
    }

    MeanFitResult result;
    for (int c = 0; c < 3; ++c) {
        result.fit.ka[c] = float(x[c]);
        result.fit.kd[c] = float(x[3 + c]);
        result.fit.ks[c] = float(x[6 + c]);
        result.mse[c] = r.segment(c * n_pairs, n_pairs).squaredNorm() / n_pairs;
    }
    result.fit.shininess = float(shininessOf(x[9]));
    result.evaluations = int(lm.nfev);
    result.status = statusName(status);
    result.seconds = timer.seconds();
    return result;
}

}  // namespace btf
