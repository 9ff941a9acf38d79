#include "synth/level_matrix.h"

#include "core/error.h"
#include "synth/color.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <string>

namespace btf {

std::vector<float> viewCoveragePyramids(const RawBtf& raw, const PyramidShape& shape) {
    std::vector<float> coverage(size_t(raw.count()) * shape.total);
    tbb::parallel_for(0, raw.count(), [&](int view) {
        buildCoveragePyramid(shape, raw.viewMask(view), &coverage[size_t(view) * shape.total]);
    });
    return coverage;
}

void buildLevelMatrices(const RawBtf& raw, const PyramidShape& shape,
                        const std::vector<float>& coverage, BorderMode border, int first_level,
                        int last_level, const std::array<bool, 3>& channels,
                        std::vector<std::array<Eigen::MatrixXf, 3>>& matrices) {
    const size_t pixels = raw.pixelCount();
    const int n = raw.count(), images = n * n;
    matrices.resize(size_t(last_level - first_level + 1));
    for (int k = first_level; k <= last_level; ++k)
        for (int c = 0; c < 3; ++c)
            if (channels[c])
                matrices[k - first_level][c].resize(Eigen::Index(shape.pixels(k)), images);

    struct Scratch {
        std::vector<float> plane, levels, gaussian;
    };
    tbb::enumerable_thread_specific<Scratch> scratch;
    std::atomic<int> bad_image{-1};
    tbb::parallel_for(0, images, [&](int image) {
        Scratch& s = scratch.local();
        s.plane.resize(pixels);
        s.levels.resize(shape.total);
        s.gaussian.resize(shape.total);
        const int view = image / n, light = image % n;
        const float* rgb = raw.image(view, light);
        for (size_t i = 0; i < pixels * 3; ++i)
            if (!std::isfinite(rgb[i])) {
                bad_image.store(image);
                return;
            }
        const float* cover = &coverage[size_t(view) * shape.total];
        for (int c = 0; c < 3; ++c) {
            if (!channels[c]) continue;
            rgbToYCbCrPlane(rgb, pixels, c, s.plane.data());
            buildFilterPyramid(shape, s.plane.data(), cover, border, s.levels.data(),
                               s.gaussian.data(), last_level);
            for (int k = first_level; k <= last_level; ++k) {
                float* column = matrices[k - first_level][c].col(image).data();
                std::copy_n(&s.levels[shape.offset(k)], shape.pixels(k), column);
            }
        }
    });
    if (bad_image.load() >= 0) {
        const int image = bad_image.load();
        throw Error("raw BTF: image view " + std::to_string(image / n) + " light " +
                    std::to_string(image % n) + " holds a non-finite value");
    }
}

}  // namespace btf
