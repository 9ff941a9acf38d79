#include "synth/horizon.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace btf {
namespace {

constexpr float kNoHeight = -std::numeric_limits<float>::infinity();
// A walk longer than this many blocks is left undecided (rays of slope ~0 over wide tiles).
constexpr int kMaxWalkSteps = 4096;

// Occluders farther than this (horizontal distance, in tiles) are left to Embree, whose
// tiled walk stops at HeightFieldMesh::kMaxTileCrossings.
constexpr double kMaxOccluderDistance = HeightFieldMesh::kMaxTileCrossings / 4;

int floorDiv(int a, int b) {
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

// The table's 2-bit decisions per (cell, light). kFarClear: every profile point beyond the
// near distance is below the ray, the stretch before it is left to a short walk.
constexpr uint8_t kUndecided = 0, kInView = 1, kOccluded = 2, kFarClear = 3;
// Lights one sweep decides at a time: 2 bits each in a 16-bit plane entry (an azimuth of the
// 81- and 151-direction sets holds at most one light per elevation ring, 5 and 7).
constexpr int kSweepLights = 8;

// Along one axis of a row-major grid of vertex values (`columns` x `rows`): for every cell
// t of that axis, padded by `pad` cells on each side, the max (or min) over its vertex
// window [t - box, t + box + 1] (of cell values with extra = 0: [t - box, t + box]). A max over a window clamped to the grid, or -inf where it
// misses the grid; a min only over a window wholly inside the grid (the surface ends at its
// border: past it a ray can be below nothing), else -inf.
std::vector<float> windowExtreme(const std::vector<float>& in, int columns, int rows, int pad,
                                 int box, bool along_columns, bool take_max, int extra = 1) {
    const int out_columns = along_columns ? columns - extra + 2 * pad : columns;
    const int out_rows = along_columns ? rows : rows - extra + 2 * pad;
    const int last = (along_columns ? columns : rows) - 1;
    constexpr float kInf = std::numeric_limits<float>::infinity();
    std::vector<float> out(size_t(out_columns) * size_t(out_rows));
    // Every output takes its window's values in ascending order from -inf (max) or +inf
    // (min), as std::max / std::min one at a time; the loops run along rows so that they
    // vectorize (the window of a row of the vertical pass is the same for the whole row).
    const auto fold = [take_max](float e, float v) {
        return take_max ? std::max(e, v) : std::min(e, v);
    };
    tbb::parallel_for(0, out_rows, [&](int r) {
        float* const row = &out[size_t(r) * size_t(out_columns)];
        if (!along_columns) {
            const int first = r - pad - box, end = r - pad + box + extra;
            const bool inside = first >= 0 && end <= last;
            std::fill_n(row, out_columns, take_max || !inside ? -kInf : kInf);
            if (!take_max && !inside) return;
            for (int t = std::max(first, 0); t <= std::min(end, last); ++t) {
                const float* const src = &in[size_t(t) * size_t(columns)];
                for (int c = 0; c < out_columns; ++c) row[c] = fold(row[c], src[c]);
            }
            return;
        }
        const float* const src = &in[size_t(r) * size_t(columns)];
        // Outputs whose window lies inside the row: one pass per window offset.
        const int inner_begin = std::min(out_columns, pad + box),
                  inner_end =
                      std::max(inner_begin, std::min(out_columns, last + pad - box - extra + 1));
        std::fill(row + inner_begin, row + inner_end, take_max ? -kInf : kInf);
        for (int d = -box; d <= box + extra; ++d) {
            const float* const shifted = src + d - pad;
            for (int c = inner_begin; c < inner_end; ++c) row[c] = fold(row[c], shifted[c]);
        }
        // The rest, whose windows reach past the row's ends.
        const auto edge = [&](int c) {
            const int cell = c - pad;
            const int first = cell - box, end = cell + box + extra;
            const bool inside = first >= 0 && end <= last;
            float e = take_max || !inside ? -kInf : kInf;
            if (take_max || inside)
                for (int t = std::max(first, 0); t <= std::min(end, last); ++t) e = fold(e, src[t]);
            row[c] = e;
        };
        for (int c = 0; c < inner_begin; ++c) edge(c);
        for (int c = inner_end; c < out_columns; ++c) edge(c);
    });
    return out;
}

// std::nextafter(x, +inf), inline: the next float above x (+inf and NaN stay as they are).
float nextUp(float x) {
    if (!(x < std::numeric_limits<float>::infinity())) return x;
    if (x == 0.0f) return std::numeric_limits<float>::denorm_min();
    uint32_t u;
    std::memcpy(&u, &x, sizeof u);
    u = x > 0.0f ? u + 1 : u - 1;
    std::memcpy(&x, &u, sizeof u);
    return x;
}

}  // namespace

// Per cell of the field: the highest and lowest vertex within `box` cells around it (the
// profile bounds of a line sample in that cell), and the range of shadow-ray origin heights
// over the cell (lowest surface point plus the least lift, highest plus the most).
struct HorizonBounds::CellBounds {
    int pad = 0;                          // box_* cover cells -pad .. n + pad - 1 per axis
    std::vector<float> box_max, box_min;  // padded grid, row-major
    std::vector<double> z_low, z_high;    // the field's cells
};

HorizonBounds::HorizonBounds(const HeightFieldMesh& mesh, const glm::vec3* lights, int light_count,
                             float lift, const HorizonOptions& options)
    : mesh_(mesh), cu_(mesh.cellsU()), cv_(mesh.cellsV()), tiled_(mesh.tiled()), lift_(lift) {
    margin_ = 0.1 * double(lift);
    wx_ = 1.0 / cu_;
    wy_ = 1.0 / cv_;
    const size_t cells = size_t(cu_) * size_t(cv_);
    std::vector<float> zmax(cells);
    top_ = kNoHeight;
    for (int k = 0; k < cv_; ++k)
        for (int i = 0; i < cu_; ++i) {
            const float h00 = mesh.vertexHeight(i, k), h10 = mesh.vertexHeight(i + 1, k);
            const float h01 = mesh.vertexHeight(i, k + 1), h11 = mesh.vertexHeight(i + 1, k + 1);
            const size_t c = size_t(k) * size_t(cu_) + size_t(i);
            zmax[c] = std::max({h00, h10, h01, h11});
            top_ = std::max(top_, zmax[c]);
        }
    // Tiled blocks must tile the period exactly, so a tiled pyramid stops at the first odd side.
    levels_.push_back(std::move(zmax));
    sizes_.push_back({cu_, cv_});
    for (;;) {
        const auto [nx, ny] = sizes_.back();
        if ((nx == 1 && ny == 1) || (tiled_ && (nx % 2 != 0 || ny % 2 != 0))) break;
        const int mx = (nx + 1) / 2, my = (ny + 1) / 2;
        std::vector<float> next(size_t(mx) * size_t(my), kNoHeight);
        const std::vector<float>& prev = levels_.back();
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                float& v = next[size_t(y / 2) * size_t(mx) + size_t(x / 2)];
                v = std::max(v, prev[size_t(y) * size_t(nx) + size_t(x)]);
            }
        levels_.push_back(std::move(next));
        sizes_.push_back({mx, my});
    }
    lights_.resize(size_t(light_count));
    for (int l = 0; l < light_count; ++l) {
        const glm::dvec3 v(lights[l]);
        const double horizontal = std::hypot(v.x, v.y);
        Light& e = lights_[size_t(l)];
        if (!(v.z > 0.0)) continue;  // at or below the horizon: never decided
        if (horizontal == 0.0) {
            e.kind = Light::Up;  // nothing lies above a point of a height field
            continue;
        }
        e.kind = Light::Slanted;
        e.dx = v.x / horizontal;
        e.dy = v.y / horizontal;
        e.slope = v.z / horizontal;
        e.horizontal = horizontal;
        // As cellRay derives them from dx, dy (cells per unit distance).
        const double du = e.dx * cu_, dv = e.dy * cv_;
        e.per_du = du != 0.0 ? 1.0 / du : 0.0;
        e.per_dv = dv != 0.0 ? 1.0 / dv : 0.0;
        e.per_slope = 1.0 / e.slope;
        e.diagonal = du != dv ? 1.0 / (du - dv) : 0.0;
    }
    if (options.table && !tiled_) buildTable(options);
}

void HorizonBounds::buildTable(const HorizonOptions& options) {
    // Lights of one azimuth share a sweep: directions within 1e-7 rad of each other drift
    // apart by far less than the half cell the profile box spares over the whole tile.
    for (int i = 0; i < int(lights_.size()); ++i) {
        Light& l = lights_[size_t(i)];
        if (l.kind != Light::Slanted) continue;
        for (size_t g = 0; g < groups_.size() && l.group < 0; ++g)
            if (std::abs(groups_[g].dx - l.dx) < 1e-7 && std::abs(groups_[g].dy - l.dy) < 1e-7)
                l.group = int(g);
        if (l.group < 0) {
            l.group = int(groups_.size());
            groups_.push_back({l.dx, l.dy, {}});
        }
        groups_[size_t(l.group)].lights.push_back(i);
    }
    if (groups_.empty()) return;
    shareAzimuths();
    // What the table keeps, allocated before the build's scratch: freed after it, the
    // scratch then leaves no hole under them that the heap cannot give back (it cost 11 MiB
    // of peak with the bounds allocated after the cell bounds).
    ahead_columns_ = ((cu_ - 1) >> kAheadShift) + 1;
    ahead_blocks_ = size_t(ahead_columns_) * size_t(((cv_ - 1) >> kAheadShift) + 1);
    ahead_.assign(groups_.size() * ahead_blocks_, -std::numeric_limits<float>::infinity());
    bytes_per_cell_ = (lights_.size() + 3) / 4;
    table_.assign(size_t(cu_) * size_t(cv_) * bytes_per_cell_, 0);
    const CellBounds cells = cellBounds(options.box_cells);
    // One azimuth at a time, its lines in parallel (a line's cells are its own), then its
    // decisions merged into the table in parallel over cells.
    for (size_t g = 0; g < groups_.size(); ++g) sweepGroup(int(g), options, cells);
}

void HorizonBounds::shareAzimuths() {
    // The steepest rise of any triangle (|grad h| <= |h_u| + |h_v|).
    double steepest = 0.0;
    for (int k = 0; k < cv_; ++k)
        for (int i = 0; i < cu_; ++i) {
            const double h00 = mesh_.vertexHeight(i, k), h10 = mesh_.vertexHeight(i + 1, k);
            const double h01 = mesh_.vertexHeight(i, k + 1), h11 = mesh_.vertexHeight(i + 1, k + 1);
            steepest = std::max({steepest, std::abs(h10 - h00) * cu_ + std::abs(h11 - h10) * cv_,
                                 std::abs(h11 - h01) * cu_ + std::abs(h01 - h00) * cv_});
        }
    for (size_t g = 0; g < groups_.size(); ++g) {
        std::vector<double> slopes;
        for (int l : groups_[g].lights) slopes.push_back(lights_[size_t(l)].slope);
        if (slopes.size() < 2) continue;
        std::sort(slopes.begin(), slopes.end());
        // A group's directions differ by under 3e-7 (buildTable); at a distance s the higher
        // ray is above the lower one by s times their slopes' difference, less the surface's
        // rise over their drift apart, s 3e-7 steepest: kept with a factor of 2 to spare.
        bool apart = true;
        for (size_t j = 1; j < slopes.size(); ++j)
            apart = apart && slopes[j] - slopes[j - 1] > 2.0 * 3e-7 * steepest;
        if (apart)
            for (int l : groups_[g].lights) lights_[size_t(l)].shared = int(g);
    }
}

HorizonBounds::CellBounds HorizonBounds::cellBounds(int box) const {
    const int vu = cu_ + 1, vv = cv_ + 1;
    std::vector<float> heights(size_t(vu) * size_t(vv));
    for (int k = 0; k < vv; ++k)
        for (int i = 0; i < vu; ++i)
            heights[size_t(k) * size_t(vu) + size_t(i)] = mesh_.vertexHeight(i, k);
    CellBounds b;
    // Separable: the vertex window of cell i along an axis is [i - box, i + box + 1]; the
    // grid is padded by `box` cells, whose boxes still reach into the field.
    b.pad = box;
    const int padded_u = cu_ + 2 * box;
    b.box_max = windowExtreme(windowExtreme(heights, vu, vv, box, box, true, true), padded_u, vv,
                              box, box, false, true);
    b.box_min = windowExtreme(windowExtreme(heights, vu, vv, box, box, true, false), padded_u, vv,
                              box, box, false, false);
    const size_t cells = size_t(cu_) * size_t(cv_);
    b.z_low.resize(cells);
    b.z_high.resize(cells);
    const double lift = lift_;
    for (int k = 0; k < cv_; ++k)
        for (int i = 0; i < cu_; ++i) {
            const double h00 = mesh_.vertexHeight(i, k), h10 = mesh_.vertexHeight(i + 1, k);
            const double h01 = mesh_.vertexHeight(i, k + 1), h11 = mesh_.vertexHeight(i + 1, k + 1);
            // The two triangles' normals (the diagonal fu = fv, as cellTest): the tracer lifts
            // origins by lift / max(n_g.z, kLeastLiftNormalZ).
            const auto normalZ = [&](double gu, double gv) {
                return 1.0 / std::sqrt(1.0 + gu * gu + gv * gv);
            };
            const double nz = std::min(normalZ((h10 - h00) / wx_, (h11 - h10) / wy_),
                                       normalZ((h11 - h01) / wx_, (h01 - h00) / wy_));
            const double most_lift =
                lift / std::max(nz * (1.0 - 1e-4), double(kLeastLiftNormalZ)) * (1.0 + 1e-4);
            const size_t c = size_t(k) * size_t(cu_) + size_t(i);
            // Slack of half the least lift below and a twentieth above: the hit point's own
            // rounding (float coordinates of order 1) is orders of magnitude smaller.
            b.z_low[c] = std::min({h00, h10, h01, h11}) + 0.5 * lift;
            b.z_high[c] = std::max({h00, h10, h01, h11}) + most_lift + 0.05 * lift;
        }
    return b;
}

// Per cell of the padded grid: the steepest rise along (dx, dy) of any triangle within `box`
// cells of it (rounded up), -inf where there is none.
std::vector<float> HorizonBounds::boxedRise(double dx, double dy, int box) const {
    std::vector<float> rise(size_t(cu_) * size_t(cv_));
    tbb::parallel_for(0, cv_, [&](int k) {
        for (int i = 0; i < cu_; ++i) {
            const double h00 = mesh_.vertexHeight(i, k), h10 = mesh_.vertexHeight(i + 1, k);
            const double h01 = mesh_.vertexHeight(i, k + 1), h11 = mesh_.vertexHeight(i + 1, k + 1);
            const double r = std::max(((h10 - h00) * dx) / wx_ + ((h11 - h10) * dy) / wy_,
                                      ((h11 - h01) * dx) / wx_ + ((h01 - h00) * dy) / wy_);
            rise[size_t(k) * size_t(cu_) + size_t(i)] = nextUp(float(r + 1e-9 * std::abs(r)));
        }
    });
    return windowExtreme(windowExtreme(rise, cu_, cv_, box, box, true, true, 0), cu_ + 2 * box, cv_,
                         box, box, false, true, 0);
}

// One azimuth's sweep. In cell units the light's horizontal direction steps one cell along
// its major axis (a) and `slope` cells along the other (b) per step, a horizontal distance
// `step` (tile units). Line l holds the samples (a + 1/2, l + slope (a + 1/2)), one per
// major cell; the cell a sample lies in belongs to that line, so a cell's centre is within
// half a cell of its line across it, and a ray from any point of the cell, at distances
// (j - a -+ 1/2) step, lies within 1 cell along a and 1 + |slope| / 2 <= 1.5 cells along b
// of sample j: inside the box of 2 cells around the sample's cell, with half a cell spare.
struct HorizonBounds::Sweep {
    const HorizonBounds& h;
    const CellBounds& cells;
    std::vector<float> rise;  // boxedRise along the azimuth
    std::vector<int> lights;
    std::vector<double> climb;  // per light of the azimuth: its rise per step
    float* ahead = nullptr;     // the azimuth's blocks in ahead_ (null: not this sweep)
    double ahead_climb = 0;     // the climb per step they are for: the azimuth's least
    bool swap = false, flip = false;
    int na = 0, nb = 0, near = 1;
    double slope = 0, step = 0;

    // Sweep coordinates (a along the light, b across) to the cell of a grid padded by `pad`.
    size_t cellIndex(int a, int b, int pad) const {
        const int i = flip ? na - 1 - a : a;
        const int u = (swap ? b : i) + pad, v = (swap ? i : b) + pad;
        return size_t(v) * size_t(h.cu_ + 2 * pad) + size_t(u);
    }
    int rowOf(int line, int a) const { return int(std::floor(line + slope * (a + 0.5))); }
    // The ahead_ block of the field cell at sweep coordinates (a, b).
    size_t blockIndex(int a, int b) const {
        const int i = flip ? na - 1 - a : a;
        const int u = swap ? b : i, v = swap ? i : b;
        return size_t(v >> kAheadShift) * size_t(h.ahead_columns_) + size_t(u >> kAheadShift);
    }
    // Samples of `line` whose row is within the padded grid, with one to spare either way;
    // first > last when there are none.
    std::pair<int, int> samples(int line) const;
    // The decisions for the sweep's lights (at most kSweepLights), 2 bits each in light
    // order, into `plane` (one entry per field cell), and the azimuth's ahead_ bounds;
    // returns the number of field cells the line holds.
    size_t line(int line, uint16_t* plane) const;
};

std::pair<int, int> HorizonBounds::Sweep::samples(int line) const {
    const int pad = cells.pad;
    if (slope == 0.0) {
        if (line < -pad || line >= nb + pad) return {0, -1};
        return {0, na - 1 + pad};
    }
    const double t0 = (-pad - line) / slope - 0.5, t1 = (nb + pad - line) / slope - 0.5;
    const double lo = std::clamp(std::floor(std::min(t0, t1)) - 1, -1.0, double(na + pad));
    const double hi = std::clamp(std::ceil(std::max(t0, t1)) + 1, -1.0, double(na + pad));
    return {std::max(0, int(lo)), std::min(na - 1 + pad, int(hi))};
}

namespace {

// *slot = max(*slot, value), atomically (lines sweep in parallel and share blocks).
void atomicMax(float* slot, float value) {
    float current;
    __atomic_load(slot, &current, __ATOMIC_RELAXED);
    while (value > current && !__atomic_compare_exchange(slot, &current, &value, true,
                                                         __ATOMIC_RELAXED, __ATOMIC_RELAXED)) {
    }
}

}  // namespace

// Far to near along the line, keeping per light the highest profile point relative to its
// ray, max (z_j - climb x_j), over the samples beyond the near distance (`visible`, upper
// bounds at the nearest distance each sample stands for) and over all samples (`occluded`,
// lower bounds at the farthest), and the near samples' steepest rise;
// and the azimuth's ahead_ bound at each cell.
size_t HorizonBounds::Sweep::line(int line, uint16_t* plane) const {
    constexpr float kNone = -std::numeric_limits<float>::infinity();
    constexpr double kUnset = -std::numeric_limits<double>::infinity();
    const int pad = cells.pad, count = int(lights.size());
    assert(count <= kSweepLights);
    double visible[kSweepLights], occluded[kSweepLights], climbs[kSweepLights],
        slopes[kSweepLights];
    for (int k = 0; k < count; ++k) {
        visible[k] = occluded[k] = kUnset;
        climbs[k] = climb[size_t(k)];
        slopes[k] = h.lights_[size_t(lights[size_t(k)])].slope;
    }
    const double margin = h.margin_;
    const float* const box_max = cells.box_max.data();
    const float* const box_min = cells.box_min.data();
    const float* const rises = rise.data();
    const double* const z_low = cells.z_low.data();
    const double* const z_high = cells.z_high.data();
    // Rings of the last `near` samples' rises and boxes' tops (slot a % near for sample a).
    std::vector<float> near_rise(size_t(near), kNone), near_box(size_t(near), kNone);
    // The least height from which a ray climbing ahead_climb a step, from a point of this
    // sample's cell, clears the boxes of the samples from here on (so does any steeper ray):
    // at distances (j - a -+ 1/2) step it is inside sample j's box and has climbed at least
    // (j - a - 1/2) climb. Far to near: ahead(a) = max(box(a) + climb / 2, ahead(a + 1) - climb).
    double ahead_of = kUnset;
    // The block the line is in and its bound so far, merged into ahead_ as the line leaves.
    constexpr size_t kNoBlock = ~size_t(0);
    size_t block = kNoBlock, field_cells = 0;
    float block_bound = kNone;
    const auto flush = [&] {
        if (ahead && block != kNoBlock) atomicMax(&ahead[block], block_bound);
    };
    const auto [first, last] = samples(line);
    for (int a = last, slot = last >= 0 ? last % near : 0; a >= first;
         --a, slot = slot == 0 ? near - 1 : slot - 1) {
        const int b = rowOf(line, a);
        const bool padded = b >= -pad && b < nb + pad;
        const size_t padded_cell = padded ? cellIndex(a, b, pad) : 0;
        // The top of the box `near` samples on: the ring's, where that sample was swept.
        const int aj = a + near;
        float top = near_box[size_t(slot)];
        if (aj > last) {
            const int bj = rowOf(line, aj);
            top = aj < na + pad && bj >= -pad && bj < nb + pad ? box_max[cellIndex(aj, bj, pad)]
                                                               : kNone;
        }
        near_rise[size_t(slot)] = padded ? rises[padded_cell] : kNone;
        near_box[size_t(slot)] = padded ? box_max[padded_cell] : kNone;
        const double box = padded ? double(box_max[padded_cell]) : kUnset;
        ahead_of = std::max(box + 0.5 * ahead_climb, ahead_of - ahead_climb);
        if (top != kNone)
            for (int k = 0; k < count; ++k)
                visible[k] = std::max(visible[k], top + margin - climbs[k] * (aj - 0.5));
        if (a >= na || b < 0 || b >= nb) continue;
        const float bottom = box_min[padded_cell];
        if (bottom != kNone)
            for (int k = 0; k < count; ++k)
                occluded[k] = std::max(occluded[k], bottom - margin - climbs[k] * (a + 0.5));
        const size_t c = cellIndex(a, b, 0);
        ++field_cells;
        const size_t cell_block = blockIndex(a, b);
        if (cell_block != block) {
            flush();
            block = cell_block;
            block_bound = kNone;
        }
        // As a float, above the double bound by more than the conversion's rounding (2^-24
        // relative) and 1e-12 over the double rounding of the sums (as below).
        block_bound = std::max(block_bound, float(ahead_of + std::abs(ahead_of) * 1.2e-7 + 1e-12));
        // Within the near distance the ray climbs from at least the lift above the surface,
        // which rises no faster than its steepest triangle along the light there (found
        // where a light's far profile is clear: most cells leave every light to the walk).
        float near_slope = kNone;
        bool near_known = false;
        const double high = z_high[c], low = z_low[c];
        unsigned packed = 0;
        for (int k = 0; k < count; ++k) {
            // A guard of 1e-12 over the double rounding of these sums (of order 1e-16).
            unsigned d = kUndecided;
            if (occluded[k] > high - climbs[k] * a + 1e-12) {
                d = kOccluded;
            } else if (visible[k] < low - climbs[k] * a - 1e-12) {
                if (!near_known) {
                    for (const float r : near_rise) near_slope = std::max(near_slope, r);
                    near_known = true;
                }
                d = slopes[k] > double(near_slope) ? kInView : kFarClear;
            }
            packed |= d << (2 * k);
        }
        plane[c] = uint16_t(packed);
    }
    flush();
    return field_cells;
}

void HorizonBounds::sweepGroup(int g, const HorizonOptions& options, const CellBounds& cells) {
    Group& group = groups_[size_t(g)];
    Sweep sw{*this, cells, boxedRise(group.dx, group.dy, options.box_cells), {}, {}};
    const double du = group.dx * cu_, dv = group.dy * cv_;  // cells per unit distance
    sw.swap = std::abs(dv) > std::abs(du);
    sw.na = sw.swap ? cv_ : cu_;
    sw.nb = sw.swap ? cu_ : cv_;
    const double major = sw.swap ? dv : du;
    sw.slope = (sw.swap ? du : dv) / std::abs(major);
    sw.step = 1.0 / std::abs(major);
    sw.flip = major < 0.0;
    sw.near = std::max(options.near_steps, 1);
    // The far samples, from `near` steps on, stand for distances from (near - 1/2) steps on.
    group.near_distance = sw.near * sw.step;
    group.ray_walk_distance = std::max(options.ray_walk_steps, 0) * sw.step;
    const int spread = int(std::ceil(std::abs(sw.slope) * sw.na)) + 2;
    // The lines write their decisions into a plane of the cells, which a row-order pass then
    // merges into the table: a line crosses rows, and writing the table's bytes along it
    // missed the cache at nearly every cell.
    const size_t cell_count = size_t(cu_) * size_t(cv_);
    std::vector<uint16_t> plane(cell_count);
    sw.ahead_climb = std::numeric_limits<double>::infinity();
    for (int l : group.lights)
        sw.ahead_climb = std::min(sw.ahead_climb, lights_[size_t(l)].slope * sw.step);
    for (size_t begin = 0; begin < group.lights.size(); begin += kSweepLights) {
        const size_t end = std::min(group.lights.size(), begin + kSweepLights);
        sw.lights.assign(group.lights.begin() + std::ptrdiff_t(begin),
                         group.lights.begin() + std::ptrdiff_t(end));
        sw.climb.clear();
        for (int l : sw.lights) sw.climb.push_back(lights_[size_t(l)].slope * sw.step);
        std::fill(plane.begin(), plane.end(), uint16_t(0));
        sw.ahead = begin == 0 ? &ahead_[size_t(g) * ahead_blocks_] : nullptr;
        std::atomic<size_t> swept{0};
        tbb::parallel_for(tbb::blocked_range<int>(-spread, sw.nb + spread + 1, 16),
                          [&](const tbb::blocked_range<int>& lines) {
                              size_t n = 0;
                              for (int line = lines.begin(); line != lines.end(); ++line)
                                  n += sw.line(line, plane.data());
                              swept += n;
                          });
        // Every cell lies on one line; should one be missed, its block's bound would be too
        // low: then the azimuth's walks go without (the bound is only a shortcut).
        assert(swept == cell_count);
        if (sw.ahead && swept != cell_count)
            std::fill_n(sw.ahead, ahead_blocks_, std::numeric_limits<float>::infinity());
        tbb::parallel_for(tbb::blocked_range<size_t>(0, cell_count, 4096),
                          [&](const tbb::blocked_range<size_t>& range) {
                              for (size_t c = range.begin(); c != range.end(); ++c) {
                                  const unsigned packed = plane[c];
                                  if (packed == 0) continue;
                                  uint8_t* bytes = &table_[c * bytes_per_cell_];
                                  for (size_t k = 0; k < sw.lights.size(); ++k) {
                                      const int l = sw.lights[k];
                                      const unsigned d = (packed >> (2 * k)) & 3u;
                                      bytes[l / 4] = uint8_t(bytes[l / 4] | (d << (2 * (l % 4))));
                                  }
                              }
                          });
    }
}

float HorizonBounds::blockMax(int m, int bx, int by) const {
    const int nx = sizes_[size_t(m)][0], ny = sizes_[size_t(m)][1];
    if (tiled_) {
        bx = ((bx % nx) + nx) % nx;
        by = ((by % ny) + ny) % ny;
    } else if (bx < 0 || by < 0 || bx >= nx || by >= ny) {
        return kNoHeight;
    }
    return levels_[size_t(m)][size_t(by) * size_t(nx) + size_t(bx)];
}

HorizonBounds::CellRay HorizonBounds::cellRay(const glm::dvec3& o, const Light& l) const {
    CellRay r;
    r.fu = o.x * cu_;
    r.fv = o.y * cv_;
    r.du = l.dx * cu_;
    r.dv = l.dy * cv_;
    r.z = o.z;
    r.slope = l.slope;
    r.diagonal = l.diagonal;
    return r;
}

__attribute__((always_inline)) inline int HorizonBounds::cellTest(const CellRay& r, int cx, int cy,
                                                                  double s0, double s1) const {
    const int i = tiled_ ? ((cx % cu_) + cu_) % cu_ : cx,
              k = tiled_ ? ((cy % cv_) + cv_) % cv_ : cy;
    const double h00 = mesh_.vertexHeight(i, k), h10 = mesh_.vertexHeight(i + 1, k);
    const double h01 = mesh_.vertexHeight(i, k + 1), h11 = mesh_.vertexHeight(i + 1, k + 1);
    // The cell's local (fu, fv) along the line; the diagonal fu = fv splits its triangles.
    const double fu0 = r.fu - cx, fv0 = r.fv - cy;
    // The gap between the ray and the surface at s: -1 below by the margin, +1 above by
    // it, 0 within it.
    const auto side = [&](double s) {
        const double fu = std::clamp(fu0 + s * r.du, 0.0, 1.0),
                     fv = std::clamp(fv0 + s * r.dv, 0.0, 1.0);
        const double h = fu >= fv ? h00 + fu * (h10 - h00) + fv * (h11 - h10)
                                  : h00 + fv * (h01 - h00) + fu * (h11 - h01);
        const double gap = r.z + s * r.slope - h;
        return gap < -margin_ ? -1 : gap > margin_ ? 1 : 0;
    };
    // Both are linear on each triangle: the ends of the stretch and, where the line crosses
    // the diagonal within it, the crossing decide.
    const int first = side(s0);
    if (first < 0) return -1;
    const int second = side(s1);
    if (second < 0) return -1;
    int result = std::min(first, second);
    if (r.diagonal != 0.0) {
        const double d = (fv0 - fu0) * r.diagonal;
        if (d > s0 && d < s1) {
            const int crossing = side(d);
            if (crossing < 0) return -1;
            result = std::min(result, crossing);
        }
    }
    return result;
}

const uint8_t* HorizonBounds::record(const glm::vec3& origin) const {
    if (table_.empty()) return nullptr;
    const int i = std::clamp(int(std::floor(double(origin.x) / wx_)), 0, cu_ - 1);
    const int k = std::clamp(int(std::floor(double(origin.y) / wy_)), 0, cv_ - 1);
    return &table_[(size_t(k) * size_t(cu_) + size_t(i)) * bytes_per_cell_];
}

namespace {

// Per record byte (4 lights), the nibbles of its InView and of its Occluded lights.
struct RecordNibbles {
    uint8_t in_view[256], occluded[256];
    RecordNibbles() {
        for (unsigned b = 0; b < 256; ++b) {
            in_view[b] = occluded[b] = 0;
            for (unsigned k = 0; k < 4; ++k) {
                const unsigned d = (b >> (2 * k)) & 3u;
                in_view[b] = uint8_t(in_view[b] | (d == kInView) << k);
                occluded[b] = uint8_t(occluded[b] | (d == kOccluded) << k);
            }
        }
    }
};
const RecordNibbles kRecordNibbles;

}  // namespace

void HorizonBounds::tableDecisions(const uint8_t* record, uint64_t* in_view, uint64_t* occluded,
                                   int words) const {
    std::fill_n(in_view, words, uint64_t(0));
    std::fill_n(occluded, words, uint64_t(0));
    assert(int(bytes_per_cell_) <= 16 * words);
    for (size_t t = 0; t < bytes_per_cell_; ++t) {
        const unsigned shift = unsigned(4 * (t % 16));
        in_view[t / 16] |= uint64_t(kRecordNibbles.in_view[record[t]]) << shift;
        occluded[t / 16] |= uint64_t(kRecordNibbles.occluded[record[t]]) << shift;
    }
}

HorizonBounds::Shadow HorizonBounds::test(const glm::vec3& origin, int light,
                                          bool near_walk) const {
    return test(record(origin), origin, light, near_walk);
}

HorizonBounds::Shadow HorizonBounds::test(const uint8_t* record, const glm::vec3& origin, int light,
                                          bool near_walk, float* tnear) const {
    if (tnear) *tnear = 0.0f;
    const Light& l = lights_[size_t(light)];
    if (!record || l.group < 0) return walk(origin, light);
    const int d = (record[light / 4] >> (2 * (light % 4))) & 3;
    if (d == kInView || d == kOccluded) return d == kInView ? Shadow::InView : Shadow::Occluded;
    if (!near_walk || (d == kUndecided && !tnear)) return Shadow::Undecided;
    const Group& g = groups_[size_t(l.group)];
    double clear = 0.0;
    const Shadow shadow =
        d == kFarClear
            ? nearWalk(origin, l, g.near_distance, Shadow::InView, tnear ? &clear : nullptr)
            : nearWalk(origin, l, g.ray_walk_distance, Shadow::Undecided, &clear);
    // A hair short of the clear stretch: the rounding of the ray's points is far below the
    // margin it cleared by.
    if (shadow == Shadow::Undecided && tnear) *tnear = float(clear / l.horizontal * (1.0 - 1e-6));
    return shadow;
}

HorizonBounds::Shadow HorizonBounds::walk(const glm::vec3& origin, int light,
                                          double max_distance) const {
    const Light& l = lights_[size_t(light)];
    if (l.kind != Light::Slanted) return l.kind == Light::Up ? Shadow::InView : Shadow::Undecided;
    const glm::dvec3 o(origin);
    const CellRay ray_cells = cellRay(o, l);
    const int top_level = int(levels_.size()) - 1;
    double s = 0.0;
    int m = 0;
    for (int step = 0; step < kMaxWalkSteps; ++step) {
        if (s >= max_distance) return Shadow::InView;  // clear by the margin up to here
        const double ray = o.z + s * l.slope;          // lowest height of the ray from s on
        if (ray > double(top_) + margin_) return Shadow::InView;
        const double px = o.x + s * l.dx, py = o.y + s * l.dy;
        if (!tiled_ && (px < 0.0 || px > 1.0 || py < 0.0 || py > 1.0)) return Shadow::InView;
        int cx = int(std::floor(px / wx_)), cy = int(std::floor(py / wy_));
        if (!tiled_) {
            cx = std::clamp(cx, 0, cu_ - 1);
            cy = std::clamp(cy, 0, cv_ - 1);
        }
        const int size = 1 << m;
        const int bx = floorDiv(cx, size), by = floorDiv(cy, size);
        // Leaving the block: the nearer of its exits along u and v.
        double exit = std::numeric_limits<double>::infinity();
        if (l.dx != 0.0)
            exit = std::min(exit, ((l.dx > 0 ? bx + 1 : bx) * size * wx_ - o.x) / l.dx);
        if (l.dy != 0.0)
            exit = std::min(exit, ((l.dy > 0 ? by + 1 : by) * size * wy_ - o.y) / l.dy);
        exit = std::max(exit, s);
        if (!(ray > double(blockMax(m, bx, by)) + margin_)) {
            if (m > 0) {
                --m;
                continue;
            }
            const int cell = cellTest(ray_cells, cx, cy, s, exit);
            // Embree's tiled walk gives up after kMaxTileCrossings tiles: decide only well
            // within them.
            if (cell < 0) return s < kMaxOccluderDistance ? Shadow::Occluded : Shadow::Undecided;
            if (cell == 0) return Shadow::Undecided;
        }
        // Past the boundary by a hair; what the hair skips is far below the margin.
        s = exit + 1e-9;
        m = std::min(m + 1, top_level);
    }
    return Shadow::Undecided;
}

HorizonBounds::Shadow HorizonBounds::nearWalk(const glm::vec3& origin, const Light& l,
                                              double max_distance, Shadow far,
                                              double* clear) const {
    constexpr double kNever = std::numeric_limits<double>::infinity();
    const CellRay r = cellRay(glm::dvec3(origin), l);
    int cx = std::clamp(int(std::floor(r.fu)), 0, cu_ - 1);
    int cy = std::clamp(int(std::floor(r.fv)), 0, cv_ - 1);
    const int step_x = r.du > 0.0 ? 1 : -1, step_y = r.dv > 0.0 ? 1 : -1;
    // Distances to the next cell boundary along u and v, and between boundaries (the light's
    // reciprocals: a walk starts with no division; the rounding is far below the margin).
    double next_x = r.du != 0.0 ? ((r.du > 0.0 ? cx + 1 : cx) - r.fu) * l.per_du : kNever;
    double next_y = r.dv != 0.0 ? ((r.dv > 0.0 ? cy + 1 : cy) - r.fv) * l.per_dv : kNever;
    const double delta_x = r.du != 0.0 ? std::abs(l.per_du) : kNever;
    const double delta_y = r.dv != 0.0 ? std::abs(l.per_dv) : kNever;
    // From this distance on the ray is above every vertex by the margin.
    const double above_all = (double(top_) + margin_ - r.z) * l.per_slope;
    const double end = std::min(max_distance, above_all);
    const float* cell_max = &levels_[0][size_t(cy) * size_t(cu_) + size_t(cx)];
    const std::ptrdiff_t row_step = std::ptrdiff_t(step_y) * cu_;
    const float* const ahead = &ahead_[size_t(l.group) * ahead_blocks_];
    // The row of blocks the walk is in (moved on as it steps along v).
    const float* ahead_row = ahead + size_t(cy >> kAheadShift) * size_t(ahead_columns_);
    // The ray less the margin: the tests below compare it with the bounds as they are.
    const double z_clear = r.z - margin_;
    double s = 0.0;
    while (s < end) {
        // The ray's lowest height in this cell, less the margin.
        const double ray = z_clear + s * r.slope;
        // Above all the azimuth's ray can pass over from this cell on: clear from here.
        if (ray > double(ahead_row[cx >> kAheadShift])) return Shadow::InView;
        const double exit = std::max(std::min(next_x, next_y), s);
        if (!(ray > double(*cell_max))) {
            const int cell = cellTest(r, cx, cy, s, exit);
            if (cell < 0) return Shadow::Occluded;
            if (cell == 0) {
                if (clear) *clear = s;
                return Shadow::Undecided;
            }
        }
        s = exit;
        if (next_x < next_y) {
            cx += step_x;
            next_x += delta_x;
            cell_max += step_x;
        } else {
            cy += step_y;
            next_y += delta_y;
            cell_max += row_step;
            ahead_row = ahead + size_t(cy >> kAheadShift) * size_t(ahead_columns_);
        }
        // Past the field's border nothing lies in the way (the table is for untiled fields).
        if (unsigned(cx) >= unsigned(cu_) || unsigned(cy) >= unsigned(cv_)) return Shadow::InView;
    }
    if (s >= above_all) return Shadow::InView;
    if (clear) *clear = s;
    return far;
}

}  // namespace btf
