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
//
// The horizon table (non-tiled fields) decides most tests with one lookup and no walk: per
// surface cell and light, InView, Occluded or undecided (2 bits), for a ray from any point
// of the cell at any origin height the tracer gives it there. One sweep per light azimuth
// along parallel lines of cells keeps, per light, the highest profile point relative to the
// light's ray (max of z - slope x), so each cell costs a constant per light. InView: beyond
// the near distance every profile point is below the ray by the margin, the profile being
// the highest vertex within a box around each line sample that holds every ray position the
// sample stands for (whatever the point in the cell and the line's offset from it), and the
// light climbs faster than the steepest triangle toward it within the near distance (the ray
// starts the lift above the surface). Occluded: some lowest vertex of such a box lies above
// the ray by the margin. Anything else the table leaves to a cell walk over a longer stretch,
// which decides nearly all of it (a near occluder, the ray above every vertex or off the
// field); where it does not, the caller's ray starts past the stretch it found clear. The same
// sweep bounds, per azimuth and 4 x 4 block of cells, the height from which a ray passing a
// point of the block clears every box ahead of it (their tops less the ray's climb to them):
// a walk whose ray is above that by the margin is in view at once (43% of stones' walk steps).
#pragma once

#include "synth/mesh.h"

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace btf {

struct HorizonOptions {
    bool table = true;  // build the horizon table where the field allows (non-tiled)
    // Line steps (cells along the line's major axis) over which the table bounds the surface
    // by its steepest rise toward the light rather than by its profile: the profile bound is
    // loose by the cell's own extent over the distance, the rise bound grows with the area it
    // covers (chosen on stones with bench-trace --only horizon).
    int near_steps = 8;
    // Cells around each line sample whose vertices bound the profile there; 2 holds every ray
    // position the sample stands for (horizon.cpp). Tests lower it to break the table.
    int box_cells = 2;
    // Line steps a test the table leaves undecided walks before the caller's ray, which then
    // starts where the walk ended: a walk finds most near occluders, and Embree's traversal
    // is costliest where the ray still skims the surface (chosen on stones by CPU time).
    int ray_walk_steps = 128;
};

class HorizonBounds {
public:
    // `lights`: unit vectors, in the order the tracer passes them; `lift`: the least height
    // of a shadow ray's origin above the surface, the lift of ray origins above the hit's
    // plane being lift / max(n_g.z, kLeastLiftNormalZ) (synth/trace.cpp).
    HorizonBounds(const HeightFieldMesh& mesh, const glm::vec3* lights, int light_count, float lift,
                  const HorizonOptions& options = {});

    static constexpr float kLeastLiftNormalZ = 0.05f;

    enum class Shadow { InView, Occluded, Undecided };
    // The shadow ray from `origin` (u, v inside the tile; height at least the lift above the
    // surface there) toward light `light`: the table, then the walk. Where the table finds
    // the profile beyond the near distance clear but cannot rule out the surface before it,
    // `near_walk` walks that short stretch instead of leaving the test undecided.
    Shadow test(const glm::vec3& origin, int light, bool near_walk = true) const;
    // test() for many lights from one origin: the table's record for the origin's cell, found
    // once (null without a table), then each light's decision from it.
    const uint8_t* record(const glm::vec3& origin) const;
    // The table's decisions in a record, as bit sets of `words` 64-bit words: bit i % 64 of
    // word i / 64 of in_view (occluded) set where it finds light i InView (Occluded) from
    // any point of the cell; test() decides the lights in neither.
    void tableDecisions(const uint8_t* record, uint64_t* in_view, uint64_t* occluded,
                        int words) const;
    // With `tnear`, a test the table leaves undecided walks a stretch first, and where it
    // stays undecided *tnear is the ray parameter (unit direction toward the light) up to
    // which the ray is clear by the margin: a ray over [*tnear, inf) decides it as a whole
    // ray would (no hit lies before), 0 where nothing is known.
    Shadow test(const uint8_t* record, const glm::vec3& origin, int light, bool near_walk = true,
                float* tnear = nullptr) const;
    // The walk alone, over horizontal distances up to `max_distance` (InView: clear that far).
    Shadow walk(const glm::vec3& origin, int light,
                double max_distance = std::numeric_limits<double>::infinity()) const;
    bool hasTable() const { return !table_.empty(); }
    int azimuthCount() const { return int(groups_.size()); }
    // Along one azimuth a ray from an origin lies below every higher light's ray, by more
    // than the surface rises over their drift apart (checked per azimuth): a decision of
    // test() (by the margin, not a ray's) that a light is in view holds for the higher
    // lights of its azimuth, as their rays would report. -1: no such azimuth.
    int sharedAzimuth(int light) const { return lights_[size_t(light)].shared; }
    double slope(int light) const { return lights_[size_t(light)].slope; }

private:
    struct Light {
        enum Kind : uint8_t { Below, Up, Slanted } kind = Below;
        double dx = 0, dy = 0;  // horizontal direction, unit
        double slope = 0;       // tan(elevation)
        double horizontal = 0;  // length of the unit direction's horizontal part
        // Reciprocals of the cells per unit distance along u and v (0 where none), of the
        // slope, and cellRay's diagonal.
        double per_du = 0, per_dv = 0, per_slope = 0, diagonal = 0;
        int group = -1;   // azimuth of the table
        int shared = -1;  // sharedAzimuth
    };
    struct Group {
        double dx = 0, dy = 0;
        std::vector<int> lights;
        double near_distance = 0;      // horizontal distance the table's far profile starts within
        double ray_walk_distance = 0;  // HorizonOptions::ray_walk_steps as a distance
    };
    struct CellBounds;
    struct Sweep;
    void buildTable(const HorizonOptions& options);
    void shareAzimuths();
    CellBounds cellBounds(int box) const;
    std::vector<float> boxedRise(double dx, double dy, int box) const;
    void sweepGroup(int g, const HorizonOptions& options, const CellBounds& cells);
    // The walk's decision over distances up to `max_distance` on a non-tiled field, cell by
    // cell without the pyramid (for the short stretches the table leaves open): at that
    // distance `far` (InView where the table found the rest clear, else Undecided); *clear,
    // when given, receives the distance up to which the ray is clear by the margin.
    Shadow nearWalk(const glm::vec3& origin, const Light& l, double max_distance, Shadow far,
                    double* clear = nullptr) const;
    // Max height of block (bx, by) of level m, unwrapped indices; -inf outside a walled block.
    float blockMax(int m, int bx, int by) const;
    // A ray in the grid's cell units, as cellTest takes it.
    struct CellRay {
        double fu = 0, fv = 0;  // the origin, in cells along u and v
        double du = 0, dv = 0;  // cells per unit of horizontal distance
        double z = 0, slope = 0;
        double diagonal = 0;  // 1 / (du - dv), 0 for a line parallel to the cells' diagonal
    };
    CellRay cellRay(const glm::dvec3& origin, const Light& l) const;
    // The ray against cell (cx, cy) (unwrapped) for s in [s0, s1]: -1 below, +1 clear, 0 close.
    int cellTest(const CellRay& ray, int cx, int cy, double s0, double s1) const;

    const HeightFieldMesh& mesh_;
    int cu_ = 0, cv_ = 0;
    double wx_ = 0, wy_ = 0;
    bool tiled_ = false;
    double margin_ = 0;
    float top_ = 0;                           // highest vertex
    std::vector<std::vector<float>> levels_;  // level m: max height over 2^m x 2^m cells
    std::vector<std::array<int, 2>> sizes_;   // blocks per axis at level m
    std::vector<Light> lights_;
    std::vector<Group> groups_;
    float lift_ = 0;
    // Per cell, 2 bits per light (horizon.cpp kInView, kOccluded, kFarClear), four to a byte.
    size_t bytes_per_cell_ = 0;
    std::vector<uint8_t> table_;
    // Per azimuth and block of 2^kAheadShift x 2^kAheadShift cells, a height that a ray toward
    // any light of the azimuth passing a point of the block above it by the margin is in view
    // from there on (+inf: none known): what lies ahead, less the climb to it of the
    // azimuth's lowest light. A walk ends there.
    static constexpr int kAheadShift = 2;
    int ahead_columns_ = 0;
    size_t ahead_blocks_ = 0;
    std::vector<float> ahead_;
};

}  // namespace btf
