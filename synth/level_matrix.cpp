#include "synth/level_matrix.h"

#include "core/error.h"
#include "synth/color.h"
#include "synth/huge_pages.h"

#include <sys/mman.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

namespace btf {
namespace {

struct Scratch {
    std::vector<float> plane, levels, gaussian;
};

// Whether all `count` values are finite.
bool finite(const float* rgb, size_t count) {
    for (size_t i = 0; i < count; ++i)
        if (!std::isfinite(rgb[i])) return false;
    return true;
}

[[noreturn]] void throwNonFinite(int image, int n) {
    throw Error("raw BTF: image view " + std::to_string(image / n) + " light " +
                std::to_string(image % n) + " holds a non-finite value");
}

// The levels first..last of channel c's filter pyramid of `plane` (image j of view j / n)
// into column j of the matrices.
void fillColumns(const PyramidShape& shape, const std::vector<float>& coverage, BorderMode border,
                 int first_level, int last_level, int c, int n, int image, const float* plane,
                 Scratch& s, std::vector<std::array<Eigen::MatrixXf, 3>>& matrices) {
    s.levels.resize(shape.total);
    s.gaussian.resize(shape.total);
    const float* cover = &coverage[size_t(image / n) * shape.total];
    buildFilterPyramid(shape, plane, cover, border, s.levels.data(), s.gaussian.data(), last_level,
                       first_level);
    for (int k = first_level; k <= last_level; ++k) {
        float* column = matrices[size_t(k - first_level)][size_t(c)].col(image).data();
        std::copy_n(&s.levels[shape.offset(k)], shape.pixels(k), column);
    }
}

void sizeMatrices(const PyramidShape& shape, int first_level, int last_level, int images,
                  const std::array<bool, 3>& channels,
                  std::vector<std::array<Eigen::MatrixXf, 3>>& matrices) {
    matrices.resize(size_t(last_level - first_level + 1));
    for (int k = first_level; k <= last_level; ++k)
        for (int c = 0; c < 3; ++c)
            if (channels[size_t(c)]) {
                Eigen::MatrixXf& m = matrices[size_t(k - first_level)][size_t(c)];
                m.resize(Eigen::Index(shape.pixels(k)), images);  // untouched until filled
                adviseHugePages(m.data(), size_t(m.size()) * sizeof(float));
            }
}

// Gives the whole 2 MB pages inside [begin, end) back to the system; they read as zeros
// after. Whole huge pages only: the kept planes are written into most of them again, and a
// huge page split by a partial release would come back in faults of 4 KB each (half a
// million of them for stones' Y, a quarter of a second on a virtual machine).
void releasePages(float* begin, float* end) {
    const uintptr_t page = uintptr_t(2) << 20;
    const uintptr_t b = (reinterpret_cast<uintptr_t>(begin) + page - 1) & ~(page - 1);
    const uintptr_t e = reinterpret_cast<uintptr_t>(end) & ~(page - 1);
    if (e > b) madvise(reinterpret_cast<void*>(b), e - b, MADV_DONTNEED);
}

}  // namespace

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
    sizeMatrices(shape, first_level, last_level, images, channels, matrices);
    tbb::enumerable_thread_specific<Scratch> scratch;
    std::atomic<int> bad_image{-1};
    tbb::parallel_for(0, images, [&](int image) {
        Scratch& s = scratch.local();
        s.plane.resize(pixels);
        const float* rgb = raw.image(image / n, image % n);
        if (!finite(rgb, pixels * 3)) {
            bad_image.store(image);
            return;
        }
        for (int c = 0; c < 3; ++c) {
            if (!channels[size_t(c)]) continue;
            rgbToYCbCrPlane(rgb, pixels, c, s.plane.data());
            fillColumns(shape, coverage, border, first_level, last_level, c, n, image,
                        s.plane.data(), s, matrices);
        }
    });
    if (bad_image.load() >= 0) throwNonFinite(bad_image.load(), n);
}

ConsumedRaw::ConsumedRaw(RawBtf& raw)
    : buffer_(std::move(raw.rgb)), n_(raw.count()), pixels_(raw.pixelCount()) {
    raw.rgb.clear();
}

size_t ConsumedRaw::liveBytes() const {
    return channel_ >= 3 ? 0 : size_t(n_) * size_t(n_) * size_t(3 - channel_) * pixels_ * 4;
}

void ConsumedRaw::buildLevels(const PyramidShape& shape, const std::vector<float>& coverage,
                              BorderMode border, int first_level, int last_level,
                              std::vector<std::array<Eigen::MatrixXf, 3>>& matrices) const {
    if (channel_ >= 3) throw Error("ConsumedRaw: every channel is taken");
    const int c = channel_, images = n_ * n_;
    const size_t record = size_t(3 - c) * pixels_;
    std::array<bool, 3> channels{false, false, false};
    channels[size_t(c)] = true;
    sizeMatrices(shape, first_level, last_level, images, channels, matrices);
    tbb::enumerable_thread_specific<Scratch> scratch;
    std::atomic<int> bad_image{-1};
    tbb::parallel_for(0, images, [&](int image) {
        Scratch& s = scratch.local();
        const float* rec = &buffer_[size_t(image) * record];
        const float* plane = rec;  // channel c's plane leads each record after Y
        if (c == 0) {
            if (!finite(rec, record)) {
                bad_image.store(image);
                return;
            }
            s.plane.resize(pixels_);
            rgbToYCbCrPlane(rec, pixels_, 0, s.plane.data());
            plane = s.plane.data();
        }
        fillColumns(shape, coverage, border, first_level, last_level, c, n_, image, plane, s,
                    matrices);
    });
    if (bad_image.load() >= 0) throwNonFinite(bad_image.load(), n_);
}

Eigen::MatrixXf ConsumedRaw::takeLevel0(const PyramidShape& shape,
                                        const std::vector<float>& coverage, BorderMode border) {
    if (channel_ >= 3) throw Error("ConsumedRaw: every channel is taken");
    const int c = channel_, n = n_;
    const size_t record = size_t(3 - c) * pixels_, kept = size_t(2 - c) * pixels_;
    const size_t view_floats = size_t(n) * record;
    std::vector<std::array<Eigen::MatrixXf, 3>> matrices;
    std::array<bool, 3> channels{false, false, false};
    channels[size_t(c)] = true;
    sizeMatrices(shape, 0, 0, n * n, channels, matrices);
    // The kept planes of view v fill [v n kept, (v + 1) n kept), its records start at
    // v n record: for the first views (v < kept / (record - kept)) the kept planes of its
    // first images may land on its later images' records, so those views are copied out
    // first. The others are read in place (a serial copy of each view took 0.3 s for Y).
    std::vector<float> view_copy;
    tbb::enumerable_thread_specific<Scratch> scratch;
    std::atomic<int> bad_image{-1};
    for (int view = 0; view < n && bad_image.load() < 0; ++view) {
        const float* records = &buffer_[size_t(view) * view_floats];
        if ((size_t(view) + 1) * kept > size_t(view) * record) {
            view_copy.assign(records, records + view_floats);
            records = view_copy.data();
        }
        tbb::parallel_for(0, n, [&](int light) {
            Scratch& s = scratch.local();
            const int image = view * n + light;
            const float* rec = records + size_t(light) * record;
            const float* planes = rec;  // channels c..2, one plane each
            if (c == 0) {
                if (!finite(rec, record)) {
                    bad_image.store(image);
                    return;
                }
                s.plane.resize(3 * pixels_);
                rgbToYCbCrPlanes(rec, pixels_, s.plane.data());
                planes = s.plane.data();
            }
            fillColumns(shape, coverage, border, 0, 0, c, n, image, planes, s, matrices);
            std::copy_n(planes + pixels_, kept, &buffer_[size_t(image) * kept]);
        });
        // Between the kept planes written so far and the first record still to read.
        releasePages(buffer_.data() + size_t(view + 1) * size_t(n) * kept,
                     buffer_.data() + size_t(view + 1) * view_floats);
    }
    if (bad_image.load() >= 0) throwNonFinite(bad_image.load(), n);
    if (++channel_ == 3) std::vector<float>().swap(buffer_);
    return std::move(matrices[0][size_t(c)]);
}

}  // namespace btf
