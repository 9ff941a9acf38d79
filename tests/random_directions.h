// Random unit vectors for the tests of the lighting models (CPU and GL).
#pragma once

#include <glm/glm.hpp>

#include <random>

namespace btf::test {

// A uniformly distributed unit vector: a normalized 3D Gaussian (near-zero draws redrawn).
inline glm::vec3 randomUnit(std::mt19937& rng) {
    std::normal_distribution<float> gauss;
    for (;;) {
        const glm::vec3 w(gauss(rng), gauss(rng), gauss(rng));
        const float len = glm::length(w);
        if (len > 1e-3f) return w / len;
    }
}

}  // namespace btf::test
