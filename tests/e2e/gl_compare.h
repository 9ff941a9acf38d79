// Comparison of two RGBA images (A = coverage) for the GL-vs-Embree and GL-vs-CPU tests.
#pragma once

#include "core/image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace btf::test {

struct ImageComparison {
    int pixels = 0;
    int both_covered = 0;
    int coverage_agree = 0;  // pixels where both or neither is covered (coverage > 0.5)
    double mse = 0;          // over RGB of pixels both cover
    double max_error = 0;
    double peak = 0;  // largest reference RGB value where both cover
    double psnr() const {
        // A perfect match (mse 0) would give infinity: report 200 dB instead, far above any
        // threshold a test uses.
        if (!(mse > 0.0)) return 200.0;
        const double p = peak > 0.0 ? peak : 1.0;
        return 10.0 * std::log10(p * p / mse);
    }
    double agreement() const { return pixels ? double(coverage_agree) / double(pixels) : 1.0; }
    std::string text() const {
        char s[200];
        std::snprintf(s, sizeof(s), "PSNR %.2f dB, max error %.3g, coverage agreement %.4f (%d/%d)",
                      psnr(), max_error, agreement(), coverage_agree, pixels);
        return s;
    }
};

// `test` and `reference` RGBA of the same size; `reference_rgb_only`: the reference has 3
// channels and is taken as fully covered.
inline ImageComparison compareImages(const Image& test, const Image& reference) {
    ImageComparison c;
    c.pixels = test.width * test.height;
    for (int y = 0; y < test.height; ++y)
        for (int x = 0; x < test.width; ++x) {
            const bool a = test.at(x, y, 3) > 0.5f;
            const bool b = reference.channels < 4 || reference.at(x, y, 3) > 0.5f;
            if (a == b) ++c.coverage_agree;
            if (!(a && b)) continue;
            ++c.both_covered;
            for (int k = 0; k < 3; ++k) {
                const double d = double(test.at(x, y, k)) - double(reference.at(x, y, k));
                c.mse += d * d;
                c.max_error = std::max(c.max_error, std::abs(d));
                c.peak = std::max(c.peak, double(reference.at(x, y, k)));
            }
        }
    if (c.both_covered) c.mse /= 3.0 * double(c.both_covered);
    return c;
}

}  // namespace btf::test
