// Counter-based random numbers for the Monte Carlo parts of the tracer.
//
// Every value is a pure function of a key and a counter: the key hashes (scene seed, view,
// pixel, sample, pass), the counter counts the values drawn from that stream. No state is
// shared between pixels, so an image does not depend on how many threads render it or in
// which order (README, "btf-synth", --threads). The hash is the 64-bit finalizer of SplitMix64
// (Steele, Lea & Flood 2014, "Fast Splittable Pseudorandom Number Generators", OOPSLA),
// applied to key + counter * golden-ratio increment, as SplitMix64 itself does.
#pragma once

#include <cstdint>

namespace btf {

// The SplitMix64 output mix: a bijection on 64-bit integers with full avalanche.
inline uint64_t mix64(uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebull;
    x ^= x >> 31;
    return x;
}

// Folds one more key component into a hash (the order of components matters).
inline uint64_t hashCombine(uint64_t hash, uint64_t value) {
    return mix64(hash ^ (value + 0x9e3779b97f4a7c15ull + (hash << 6) + (hash >> 2)));
}

// What each `pass` of a pixel sample's stream is used for, so streams never overlap.
enum class RngPass : uint32_t {
    PixelJitter = 0,  // the sample's position in its pixel stratum
    BouncePath = 1,   // interreflection path j uses pass BouncePath + j
};

class Rng {
public:
    // `view` identifies the view direction (trace.cpp uses a hash of its angles, so an image
    // rendered alone matches the same view in the full BTF).
    Rng(uint64_t seed, uint64_t view, uint64_t pixel, uint64_t sample, uint64_t pass)
        : key_(hashCombine(
              hashCombine(
                  hashCombine(hashCombine(mix64(seed ^ 0x5851f42d4c957f2dull), view), pixel),
                  sample),
              pass)) {}

    // Uniform in [0, 1): the top 24 bits, so the value is exact in float and never 1.
    float uniform() {
        const uint64_t bits = mix64(key_ + (++counter_) * 0x9e3779b97f4a7c15ull);
        return float(bits >> 40) * (1.0f / 16777216.0f);
    }

    uint64_t key() const { return key_; }

private:
    uint64_t key_;
    uint64_t counter_ = 0;
};

}  // namespace btf
