#include "check/compare.h"

#include "core/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace btf {
namespace {

bool covered(const Image& image, int x, int y) {
    return image.at(x, y, 3) > kCoverageThreshold;
}

// Grey of empty pixels and of the gaps between panels.
constexpr std::array<float, 3> kEmptyGrey{0.15f, 0.15f, 0.15f};
constexpr std::array<float, 3> kGapGrey{0.5f, 0.5f, 0.5f};

// Linear to sRGB, for display only.
float srgb(float linear) {
    if (!(linear > 0.0f)) return 0.0f;  // negative, zero or NaN: black
    const float x = std::min(linear, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

// The difference scale's colour at t in [0, 1].
std::array<float, 3> ramp(float t) {
    static constexpr std::array<std::array<float, 3>, 6> kStops{{{0.0f, 0.0f, 0.0f},
                                                                 {0.0f, 0.0f, 1.0f},
                                                                 {0.0f, 1.0f, 1.0f},
                                                                 {0.0f, 1.0f, 0.0f},
                                                                 {1.0f, 1.0f, 0.0f},
                                                                 {1.0f, 0.0f, 0.0f}}};
    const float x = std::clamp(t, 0.0f, 1.0f) * float(kStops.size() - 1);
    const size_t i = std::min(size_t(x), kStops.size() - 2);
    const float f = x - float(i);
    std::array<float, 3> c;
    for (size_t k = 0; k < 3; ++k) c[k] = kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k]);
    return c;
}

}  // namespace

double PairMetrics::psnr() const {
    // A perfect match has no finite PSNR; the floor keeps JSON and medians finite.
    return 10.0 * std::log10(1.0 / std::max(mse, 1e-20));
}

double PairMetrics::coverageAgreement() const {
    return pixels > 0 ? double(coverage_agree) / double(pixels) : 1.0;
}

PairMetrics compareRenders(const Image& gl, const Image& embree) {
    requireRgba(gl, "the GL");
    requireRgba(embree, "the Embree");
    if (gl.width != embree.width || gl.height != embree.height)
        throw Error("the GL and Embree images differ in size");
    PairMetrics m;
    m.pixels = gl.width * gl.height;
    double sum = 0;
    for (int y = 0; y < gl.height; ++y)
        for (int x = 0; x < gl.width; ++x) {
            const bool a = covered(gl, x, y), b = covered(embree, x, y);
            m.gl_covered += a;
            m.embree_covered += b;
            m.coverage_agree += a == b;
            if (!(a && b)) continue;
            ++m.both_covered;
            for (int c = 0; c < 3; ++c) {
                const double d = double(gl.at(x, y, c)) - double(embree.at(x, y, c));
                // a non-finite pixel must fail the check loudly, not vanish from a max()
                const double e = std::isfinite(d) ? std::abs(d) : 1e30;
                sum += e * e;
                m.max_error = std::max(m.max_error, e);
            }
        }
    if (m.both_covered > 0) m.mse = sum / (3.0 * double(m.both_covered));
    return m;
}

Image resolveSamples(const Image& fine, int fx, int fy) {
    requireRgba(fine, "the supersampled GL");
    if (fx < 1 || fy < 1 || fine.width % fx != 0 || fine.height % fy != 0)
        throw Error("supersampled image does not divide into the sample grid");
    if (fx == 1 && fy == 1) return fine;
    const int w = fine.width / fx, h = fine.height / fy;
    Image out(w, h, 4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int hits = 0;
            std::array<double, 3> rgb{0, 0, 0};
            for (int sy = 0; sy < fy; ++sy)
                for (int sx = 0; sx < fx; ++sx) {
                    const int px = x * fx + sx, py = y * fy + sy;
                    if (!covered(fine, px, py)) continue;
                    ++hits;
                    for (int c = 0; c < 3; ++c) rgb[size_t(c)] += fine.at(px, py, c);
                }
            float* t = out.texel(x, y);
            // no hit: radiance 0, as the tracer leaves an empty pixel
            for (int c = 0; c < 3; ++c) t[c] = hits ? float(rgb[size_t(c)] / hits) : 0.0f;
            t[3] = float(hits) / float(fx * fy);
        }
    return out;
}

Image differenceImage(const Image& gl, const Image& embree) {
    requireRgba(gl, "the GL");
    requireRgba(embree, "the Embree");
    Image out(gl.width, gl.height, 3);
    const float log_low = std::log10(kDiffScaleLow), log_high = std::log10(kDiffScaleHigh);
    for (int y = 0; y < gl.height; ++y)
        for (int x = 0; x < gl.width; ++x) {
            const bool a = covered(gl, x, y), b = covered(embree, x, y);
            std::array<float, 3> c = kEmptyGrey;
            if (a && b) {
                float e = 0.0f;
                for (int k = 0; k < 3; ++k) {
                    const float d = std::abs(gl.at(x, y, k) - embree.at(x, y, k));
                    e = std::isfinite(d) ? std::max(e, d) : kDiffScaleHigh;
                }
                // the floor keeps log10 finite for an exact match
                const float t = (std::log10(std::max(e, 0.1f * kDiffScaleLow)) - log_low) /
                                (log_high - log_low);
                c = ramp(t);
            } else if (a) {
                c = {1.0f, 0.0f, 1.0f};
            } else if (b) {
                c = {1.0f, 1.0f, 1.0f};
            }
            for (int k = 0; k < 3; ++k) out.at(x, y, k) = c[size_t(k)];
        }
    return out;
}

Image sideBySide(const Image& gl, const Image& embree, const Image& difference, int scale) {
    scale = std::max(scale, 1);
    const int w = gl.width * scale, h = gl.height * scale, gap = 1;
    Image out(3 * w + 2 * gap, h, 3);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int k = 0; k < 3; ++k) out.at(x, y, k) = kGapGrey[size_t(k)];
    const Image* panels[3] = {&gl, &embree, &difference};
    for (int p = 0; p < 3; ++p) {
        const Image& src = *panels[p];
        const int x0 = p * (w + gap);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int sx = x / scale, sy = y / scale;
                float* t = out.texel(x0 + x, y);
                if (p == 2) {
                    for (int k = 0; k < 3; ++k) t[k] = src.at(sx, sy, k);
                } else if (!covered(src, sx, sy)) {
                    for (int k = 0; k < 3; ++k) t[k] = kEmptyGrey[size_t(k)];
                } else {
                    for (int k = 0; k < 3; ++k) t[k] = srgb(src.at(sx, sy, k));
                }
            }
    }
    return out;
}

}  // namespace btf
