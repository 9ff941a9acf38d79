// CPU reconstruction from a package (thesis algorithm 3) and the fitted mean it may use.
#include "core/package_internal.h"

#include "core/error.h"
#include "core/shared_glsl.h"
#include "core/ycbcr.h"

#include <algorithm>

namespace btf {

MeanFit meanFitFromImage(const Image& image) {
    MeanFit fit;
    for (int c = 0; c < 3; ++c) {
        fit.ka[c] = image.at(0, 0, c);
        fit.kd[c] = image.at(1, 0, c);
        fit.ks[c] = image.at(2, 0, c);
    }
    fit.shininess = image.at(3, 0, 0);
    return fit;
}

Image meanFitImage(const MeanFit& fit) {
    Image image(4, 1, 3);
    for (int c = 0; c < 3; ++c) {
        image.at(0, 0, c) = fit.ka[c];
        image.at(1, 0, c) = fit.kd[c];
        image.at(2, 0, c) = fit.ks[c];
    }
    image.at(3, 0, 0) = fit.shininess;
    return image;
}

glm::vec3 evalMeanFit(const MeanFit& fit, const glm::vec3& light, const glm::vec3& view) {
    return glsl::meanFit(fit.ka, fit.kd, fit.ks, fit.shininess, light, view);  // the shaders' own
}

Image reconstructImage(const Package& package, int view, int light, int finest_level,
                       bool fitted_mean) {
    const PackageInfo& info = package.info;
    const PackageLayout layout = packageLayout(info);
    const DirectionSet set = info.directionSet();
    const int r = info.resolution;
    const int levels = info.levels();
    if (view < 0 || view >= set.count() || light < 0 || light >= set.count())
        throw Error("reconstructImage: view/light index out of range");
    if (fitted_mean && !package.mean_fit)
        throw Error("reconstructImage: the package has no fitted mean (btf:mean is direct)");
    glm::vec3 mu = meanValue(package, view, light);
    if (fitted_mean)
        mu = evalMeanFit(*package.mean_fit, set.direction(light).vector(),
                         set.direction(view).vector());
    Image out(r, r, 3);
    for (int y = 0; y < r; ++y) {
        for (int x = 0; x < r; ++x) {
            glm::vec3 ycc = mu;
            for (int k = std::max(finest_level, 0); k < levels; ++k) {
                for (int c = 0; c < 3; ++c) {
                    for (int j = 0; j < info.level_components[k][c]; ++j)
                        ycc[c] += weightValue(package, layout, k, c, j, x >> k, y >> k) *
                                  eigenValue(package, layout, k, c, j, view, light);
                }
            }
            const glm::vec3 rgb = ycbcrToRgb(ycc);
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = rgb[c];
        }
    }
    return out;
}

}  // namespace btf
