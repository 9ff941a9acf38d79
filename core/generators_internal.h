// Shared pieces of the generators (core/generators.h): grid coordinates, hashing, periodic
// noise and the run functions defined in generators_*.cpp. Not for use outside them.
#pragma once

#include "core/generators.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace btf::gen {

// Runs row(j) for rows 0..height-1 in parallel: for generators whose texels depend only on
// their own position and read-only state, so the image is the serial loop's, bit for bit.
template <class Row>
void forEachRow(int height, const Row& row) {
    tbb::parallel_for(0, height, [&](int j) { row(j); });
}

// Texture coordinate of column i / row j on the scene grid (core/scene.h). A 1-texel axis
// sits at 0 (its (N - 1) denominator would be zero).
inline double gridU(int i, int width, bool tiled) {
    if (tiled) return double(i) / width;
    return width > 1 ? double(i) / (width - 1) : 0.0;
}
inline double gridV(int j, int height, bool tiled) {
    if (tiled) return 1.0 - double(j) / height;
    return height > 1 ? 1.0 - double(j) / (height - 1) : 0.0;
}

// SplitMix64 finaliser (Steele et al. 2014): a bijective 64-bit mix, good enough to turn
// lattice coordinates and seeds into independent-looking values.
inline uint64_t mix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}
inline uint64_t hashInts(uint64_t seed, int64_t a, int64_t b = 0, uint64_t salt = 0) {
    return mix64(mix64(mix64(seed ^ (salt * 0x632be59bd9b4e019ull)) ^ uint64_t(a)) ^ uint64_t(b));
}
// Uniform in [0, 1) from the top 53 bits.
inline double unitFromHash(uint64_t h) {
    return double(h >> 11) * (1.0 / 9007199254740992.0);
}
inline double hashUnit(uint64_t seed, int64_t a, int64_t b = 0, uint64_t salt = 0) {
    return unitFromHash(hashInts(seed, a, b, salt));
}

// A deterministic stream of uniform numbers (placement of objects).
class Random {
public:
    explicit Random(uint64_t seed) : state_(mix64(seed)) {}
    double uniform() { return unitFromHash(mix64(state_++)); }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

private:
    uint64_t state_;
};

inline int wrapIndex(int64_t i, int period) {
    const int64_t m = i % period;
    return int(m < 0 ? m + period : m);
}

inline double smoothstep(double edge0, double edge1, double x) {
    const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}
inline double lerp(double a, double b, double t) {
    return a + (b - a) * t;
}

// Perlin-style gradient noise on an integer lattice that repeats every `period` cells, so
// noise evaluated at (u * period, v * period) tiles the unit square. Roughly in [-1, 1].
double gradientNoise(double x, double y, int period, uint64_t seed);

// Sum of `octaves` noise layers, frequency doubling and amplitude times `persistence` per
// layer, the first with `period` cells across the unit square; normalised by the total
// amplitude, so roughly in [-1, 1]. (u, v) in texture space.
double fbm(double u, double v, int period, int octaves, double persistence, uint64_t seed);

// Parameter access for the run functions (the parameters are complete and valid).
inline double num(const GeneratorInput& in, const char* name) {
    return in.params.at(name).get<double>();
}
inline int integer(const GeneratorInput& in, const char* name) {
    return in.params.at(name).get<int>();
}
inline uint64_t seed(const GeneratorInput& in) {
    return in.params.at("seed").get<uint64_t>();
}

// Run functions, one per generator (generators_natural.cpp, generators_shapes.cpp).
Image runStones(const GeneratorInput& in);
Image runStonesAlbedo(const GeneratorInput& in);
Image runIslands(const GeneratorInput& in);
Image runIslandsAlbedo(const GeneratorInput& in);
Image runIslandsSpecular(const GeneratorInput& in);
Image runNoise(const GeneratorInput& in);
Image runWood(const GeneratorInput& in);
Image runObjects(const GeneratorInput& in);
Image runText(const GeneratorInput& in);
Image runTextAlbedo(const GeneratorInput& in);
Image runPlane(const GeneratorInput& in);
Image runVGroove(const GeneratorInput& in);

// Checks the text parameter of the text generator against the built-in font; returns an
// empty string when every character is drawable, else a message naming the first bad one.
std::string textProblem(const std::string& text);

}  // namespace btf::gen
