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
    return PackageReconstruction(package, finest_level).image(view, light, fitted_mean);
}

PackageReconstruction::PackageReconstruction(const Package& package, int finest_level)
    : package_(package), layout_(packageLayout(package.info)), set_(package.info.directionSet()) {
    const PackageInfo& info = package.info;
    const int r = info.resolution;
    for (int k = std::max(finest_level, 0); k < info.levels(); ++k)
        for (int c = 0; c < 3; ++c)
            for (int j = 0; j < info.level_components[k][c]; ++j) terms_.push_back({k, c, j});
    weights_.resize(terms_.size() * size_t(r) * r);
    float* w = weights_.data();
    for (const Term& t : terms_)
        for (int y = 0; y < r; ++y)
            for (int x = 0; x < r; ++x)
                *w++ = weightValue(package, layout_, t.level, t.channel, t.component, x >> t.level,
                                   y >> t.level);
}

Image PackageReconstruction::image(int view, int light, bool fitted_mean) const {
    const size_t pixels = size_t(package_.info.resolution) * package_.info.resolution;
    if (view < 0 || view >= set_.count() || light < 0 || light >= set_.count())
        throw Error("reconstructImage: view/light index out of range");
    if (fitted_mean && !package_.mean_fit)
        throw Error("reconstructImage: the package has no fitted mean (btf:mean is direct)");
    glm::vec3 mu = meanValue(package_, view, light);
    if (fitted_mean)
        mu = evalMeanFit(*package_.mean_fit, set_.direction(light).vector(),
                         set_.direction(view).vector());
    // One plane per channel, so each term is a contiguous multiply-add over the image.
    std::vector<float> ycc(3 * pixels);
    for (int c = 0; c < 3; ++c) std::fill_n(ycc.begin() + c * pixels, pixels, mu[c]);
    const float* w = weights_.data();
    for (const Term& t : terms_) {
        const float e = eigenValue(package_, layout_, t.level, t.channel, t.component, view, light);
        float* plane = ycc.data() + t.channel * pixels;
        for (size_t p = 0; p < pixels; ++p) plane[p] += w[p] * e;
        w += pixels;
    }
    Image out(package_.info.resolution, package_.info.resolution, 3);
    for (size_t p = 0; p < pixels; ++p) {
        const glm::vec3 rgb = ycbcrToRgb({ycc[p], ycc[pixels + p], ycc[2 * pixels + p]});
        for (int c = 0; c < 3; ++c) out.data[p * 3 + c] = rgb[c];
    }
    return out;
}

}  // namespace btf
