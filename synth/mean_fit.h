// The 10-parameter Blinn-Phong fit of the mean ABRDF (thesis 3.3.2, eq. 3.12, and 5.3.2;
// Ma et al. 2005 fit Y only, the thesis fits Y, Cb and Cr with a shared shininess):
//     mu_c(view, light) ~ ka_c + kd_c (n.l) + ks_c (n.h)^s,   c = Y, Cb, Cr,
// solved by Levenberg-Marquardt (Eigen's unsupported NonLinearOptimization module, analytic
// Jacobian) from the best of a coarse shininess grid with the 9 linear parameters solved
// exactly for each grid value. The model is core/package.h's evalMeanFit.
#pragma once

#include "core/directions.h"

#include "core/package.h"

#include <array>
#include <string>
#include <vector>

namespace btf {

struct MeanFitResult {
    MeanFit fit;
    std::array<double, 3> mse{0.0, 0.0, 0.0};  // per channel, over the 6561 directions
    double seconds = 0.0;
    int evaluations = 0;  // LM function evaluations
    std::string status;   // LM's stopping reason
};

// `mean` holds n^2 x 3 values for the n directions of `set`: mean[(view * n + light) * 3 +
// c] (6561 x 3 for the default set). Precondition: finite. The result is finite, with
// shininess in [kMinFitShininess, kMaxFitShininess].
MeanFitResult fitMean(const std::vector<float>& mean,
                      const DirectionSet& set = DirectionSet::thesis());

// The fitted model at the set's n x n direction pairs, in the same layout as `mean`.
std::vector<float> evalMeanFitTable(const MeanFit& fit,
                                    const DirectionSet& set = DirectionSet::thesis());

}  // namespace btf
