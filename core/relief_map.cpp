// Relief map: the height samples with their relaxed cone ratios and slopes, and the one
// reconstruction of the surface (README, "Surface") the synthesizer shades and the relief
// shader steps through, which is the shader's relief_cell.glsl. Cone ratios: core/relief_cones.cpp; ray stepping: core/relief_trace.cpp.
#include "core/relief_map.h"

#include "core/error.h"
#include "core/relief_cones.h"
#include "core/shared_glsl.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace btf {

using relief::Cell;
using relief::Grid;

namespace {

void validate(const Image& height, bool check_values) {
    if (height.channels != 1)
        throw Error("relief map: height image must have 1 channel, got " +
                    std::to_string(height.channels));
    if (height.width < 2 || height.height < 2)
        throw Error("relief map: height image must be at least 2 x 2, got " +
                    std::to_string(height.width) + " x " + std::to_string(height.height));
    if (!check_values) return;
    for (int j = 0; j < height.height; ++j) {
        for (int i = 0; i < height.width; ++i) {
            const float h = height.at(i, j);
            if (!(h >= 0.0f && h <= 1.0f))  // also refuses NaN
                throw Error("relief map: height sample (" + std::to_string(i) + ", " +
                            std::to_string(j) + ") = " + std::to_string(h) +
                            " is not a finite value in [0, 1]");
        }
    }
}

}  // namespace

SurfaceCell ReliefMap::cellAt(float u, float v) const {
    SurfaceCell cell;
    glsl::locateCell({u, v}, {width, height}, tiled, cell.c00, cell.c11, cell.fu, cell.fv);
    cell.c10 = {cell.c11.x, cell.c00.y};
    cell.c01 = {cell.c00.x, cell.c11.y};
    return cell;
}

glsl::Cell ReliefMap::cornersAt(float u, float v) const {
    const SurfaceCell c = cellAt(u, v);
    const auto texel = [&](const glm::ivec2& t) {
        const float* p = texels.texel(t.x, t.y);
        return glm::vec4(p[0], p[1], p[2], p[3]);
    };
    return {texel(c.c00), texel(c.c10), texel(c.c01), texel(c.c11), c.fu, c.fv};
}

SurfaceTriangle ReliefMap::triangleAt(float u, float v) const {
    const SurfaceCell c = cellAt(u, v);
    SurfaceTriangle t;
    t.texel = {c.c00, c.fu >= c.fv ? c.c10 : c.c01, c.c11};
    t.weight = glsl::cellWeights(c.fu, c.fv);
    return t;
}

float ReliefMap::heightAt(float u, float v) const {
    const SurfaceCell c = cellAt(u, v);
    const auto h = [&](const glm::ivec2& t) { return texels.at(t.x, t.y, kReliefHeight); };
    return glsl::triangulated(h(c.c00), h(c.c10), h(c.c01), h(c.c11), c.fu, c.fv);
}

glm::vec3 ReliefMap::normalAt(float u, float v) const {
    return glsl::cellNormal(cornersAt(u, v));
}

float ReliefMap::coneRatioAlong(float u, float v, const glm::vec2& direction) const {
    return glsl::cellConeRatio(cornersAt(u, v), {spacingU(), spacingV()}, direction);
}

float referenceConeRatio(const Image& height, bool tiled, ConeAlgorithm algorithm, int i, int j) {
    validate(height, false);
    if (i < 0 || i >= height.width || j < 0 || j >= height.height)
        throw Error("relief map: sample (" + std::to_string(i) + ", " + std::to_string(j) +
                    ") is outside the " + std::to_string(height.width) + " x " +
                    std::to_string(height.height) + " height image");
    const Grid g = relief::heightGrid(height, tiled);
    return relief::plainConeRatio(g, algorithm, i, g.rowOf(j));  // rowOf is its own inverse
}

namespace {

// Heights and slopes of every texel, cone channel 0. Slopes of the volume height per unit u and
// v: central differences, one-sided at the border of a non-tiled map, wrapped when tiled
// (README, "Surface").
ReliefMap surfaceOf(const Grid& g, float depth) {
    ReliefMap map;
    map.width = g.w;
    map.height = g.h;
    map.tiled = g.tiled;
    map.depth = depth;
    map.texels = Image(g.w, g.h, kReliefChannels);
    const float du = map.spacingU(), dv = map.spacingV();
    const auto slope = [&](int i, int k, bool along_u) {
        int lo = 0, hi = 0;
        glsl::slopeSamples(along_u ? i : k, along_u ? g.w : g.h, g.tiled, lo, hi);
        const float a = along_u ? g.atAny(lo, k) : g.atAny(i, lo);
        const float b = along_u ? g.atAny(hi, k) : g.atAny(i, hi);
        return glsl::sampleSlope(a, b, lo, hi, along_u ? du : dv, depth);
    };
    tbb::parallel_for(tbb::blocked_range<int>(0, g.h), [&](const tbb::blocked_range<int>& rows) {
        for (int k = rows.begin(); k != rows.end(); ++k) {
            for (int i = 0; i < g.w; ++i) {
                float* texel = map.texels.texel(i, g.rowOf(k));
                texel[kReliefHeight] = g.at(i, k);
                texel[kReliefCone] = 0.0f;
                texel[kReliefSlopeU] = slope(i, k, true);
                texel[kReliefSlopeV] = slope(i, k, false);
            }
        }
    });
    return map;
}

}  // namespace

ReliefMap buildReliefSurface(const Image& height, float depth, bool tiled) {
    validate(height, false);
    return surfaceOf(relief::heightGrid(height, tiled), depth);
}

ReliefMap buildReliefMap(const Image& height, float depth, bool tiled, ConeAlgorithm algorithm) {
    validate(height, true);
    if (!(std::isfinite(depth) && depth > 0.0f))
        throw Error("relief map: depth must be finite and > 0, got " + std::to_string(depth));
    const Grid g = relief::heightGrid(height, tiled);
    ReliefMap map = surfaceOf(g, depth);
    const std::vector<float> ratios = relief::coneRatios(g, algorithm);
    for (int k = 0; k < g.h; ++k)
        for (int i = 0; i < g.w; ++i)
            map.texels.texel(i, g.rowOf(k))[kReliefCone] = ratios[size_t(k) * g.w + i];
    return map;
}

}  // namespace btf
