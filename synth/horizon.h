// A shadow test for the triangulated height field that decides nearly every shadow ray
// without Embree, and leaves the rest to it (horizon mapping's observation, Max 1988,
// "Horizon mapping: shadows for bump-mapped surfaces": along one azimuth a height field
// occludes by its profile alone, evaluated here per ray on a max-height pyramid).
//
// A shadow ray of a height field climbs with slope t = tan(elevation) along the light's
// horizontal direction d from its origin o above the surface (the tracer's lift). It walks
// the cells its horizontal line crosses on a max-height pyramid of the cells (README,
// "Surface"): a block is passed when the ray, rising, enters it above the block's highest
// vertex; otherwise the walk descends, and in a single cell it compares the ray with the two
// triangles exactly, at the ends of the pieces of the line inside each triangle (both are
// linear there). Clear by more than a margin everywhere until the ray is above the highest
// vertex, or has left a walled block (the walls' top is the surface's border, which the walk
// has covered): in view. Below a triangle by more than the margin somewhere: the ray has
// entered the solid, occluded. Within the margin anywhere: undecided, and the caller traces
// the ray. The margin (a tenth of the lift, in double precision) is far above the rounding of
// either side, so every decision is the one a watertight Embree ray would report, and images
// are bit-identical with or without the test (tests/synth/horizon_test.cpp compares against
// brute-force rays). Tiled surfaces wrap.
#pragma once

#include "synth/mesh.h"

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace btf {

class HorizonBounds {
public:
    // `lights`: unit vectors, in the order the tracer passes them; `lift`: the least height
    // of a shadow ray's origin above the surface.
    HorizonBounds(const HeightFieldMesh& mesh, const glm::vec3* lights, int light_count,
                  float lift);

    enum class Shadow { InView, Occluded, Undecided };
    // The shadow ray from `origin` (u, v inside the tile; height at least the lift above the
    // surface there) toward light `light`.
    Shadow test(const glm::vec3& origin, int light) const;

private:
    struct Light {
        enum Kind : uint8_t { Below, Up, Slanted } kind = Below;
        double dx = 0, dy = 0;  // horizontal direction, unit
        double slope = 0;       // tan(elevation)
    };
    // Max height of block (bx, by) of level m, unwrapped indices; -inf outside a walled block.
    float blockMax(int m, int bx, int by) const;
    // The ray against cell (cx, cy) (unwrapped) for s in [s0, s1]: -1 below, +1 clear, 0 close.
    int cellTest(const glm::dvec3& o, const Light& l, int cx, int cy, double s0, double s1) const;

    const HeightFieldMesh& mesh_;
    int cu_ = 0, cv_ = 0;
    double wx_ = 0, wy_ = 0;
    bool tiled_ = false;
    double margin_ = 0;
    float top_ = 0;                           // highest vertex
    std::vector<std::vector<float>> levels_;  // level m: max height over 2^m x 2^m cells
    std::vector<std::array<int, 2>> sizes_;   // blocks per axis at level m
    std::vector<Light> lights_;
};

}  // namespace btf
