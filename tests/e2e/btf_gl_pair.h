// The GL BTF path for one (view, light) pair against the package's CPU reconstruction, for
// the end-to-end tests that check the renderer reproduces reconstructImage.
#pragma once

#include "core/directions.h"
#include "core/image.h"
#include "runtime/headless.h"
#include "runtime/textures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace btf::test {

// The BTF as the renderer draws it for one pair: rectified, R x R pixels, the nearest
// direction and lod 0, which is what reconstructImage(package, view, light, 0) computes.
inline Image renderBtfPair(HeadlessRenderer& gl, const Direction& view, const Direction& light,
                           int resolution) {
    ViewSpec spec;
    spec.theta = view.theta;
    spec.phi = view.phi;
    spec.rectified = true;
    spec.width = spec.height = resolution;
    RenderSettings settings;
    settings.mode = RenderMode::Btf;
    settings.interpolation = Interpolation::Nearest;
    settings.lod = 0.0f;
    settings.light = light.vector();
    return gl.render(makeCamera(gl.textures().info(), spec), settings);
}

// Every pixel `image` covers (alpha >= 0.5) equals `reference` in RGB; elsewhere the
// reconstruction holds only the border filling, which the renderer discards with the
// silhouette. Returns the covered count; the first mismatch fails the test and stops.
inline int expectCoveredPixelsMatch(const Image& image, const Image& reference,
                                    const std::string& where) {
    double scale = 0.0;
    for (float x : reference.data) scale = std::max(scale, double(std::abs(x)));
    // float sums of ~70 terms in another order: ~1e-6 of the values' scale
    const double tolerance = 2e-5 * (1.0 + scale);
    int covered = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            if (image.at(x, y, 3) < 0.5f) continue;
            ++covered;
            for (int c = 0; c < 3; ++c)
                if (std::abs(double(image.at(x, y, c)) - reference.at(x, y, c)) > tolerance) {
                    ADD_FAILURE() << where << " pixel " << x << "," << y << " channel " << c
                                  << ": GL " << image.at(x, y, c) << ", reconstruction "
                                  << reference.at(x, y, c) << " (tolerance " << tolerance << ")";
                    return covered;
                }
        }
    return covered;
}

}  // namespace btf::test
