#include "synth/horizon.h"

#include <algorithm>
#include <cmath>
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

}  // namespace

HorizonBounds::HorizonBounds(const HeightFieldMesh& mesh, const glm::vec3* lights, int light_count,
                             float lift)
    : mesh_(mesh), cu_(mesh.cellsU()), cv_(mesh.cellsV()), tiled_(mesh.tiled()) {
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

int HorizonBounds::cellTest(const glm::dvec3& o, const Light& l, int cx, int cy, double s0,
                            double s1) const {
    const int i = tiled_ ? ((cx % cu_) + cu_) % cu_ : cx,
              k = tiled_ ? ((cy % cv_) + cv_) % cv_ : cy;
    const double h00 = mesh_.vertexHeight(i, k), h10 = mesh_.vertexHeight(i + 1, k);
    const double h01 = mesh_.vertexHeight(i, k + 1), h11 = mesh_.vertexHeight(i + 1, k + 1);
    // The cell's local (fu, fv) along the line; the diagonal fu = fv splits its triangles.
    const double fu0 = o.x / wx_ - cx, fv0 = o.y / wy_ - cy;
    const double du = l.dx / wx_, dv = l.dy / wy_;
    double points[3] = {s0, s1, s1};
    if (du != dv) {
        const double d = (fv0 - fu0) / (du - dv);
        if (d > s0 && d < s1) points[2] = d;
    }
    int result = 1;
    for (const double s : points) {
        const double fu = std::clamp(fu0 + s * du, 0.0, 1.0),
                     fv = std::clamp(fv0 + s * dv, 0.0, 1.0);
        const double h = fu >= fv ? h00 + fu * (h10 - h00) + fv * (h11 - h10)
                                  : h00 + fv * (h01 - h00) + fu * (h11 - h01);
        const double gap = o.z + s * l.slope - h;
        if (gap < -margin_) return -1;
        if (!(gap > margin_)) result = 0;
    }
    return result;
}

HorizonBounds::Shadow HorizonBounds::test(const glm::vec3& origin, int light) const {
    const Light& l = lights_[size_t(light)];
    if (l.kind != Light::Slanted) return l.kind == Light::Up ? Shadow::InView : Shadow::Undecided;
    const glm::dvec3 o(origin);
    const int top_level = int(levels_.size()) - 1;
    double s = 0.0;
    int m = 0;
    for (int step = 0; step < kMaxWalkSteps; ++step) {
        const double ray = o.z + s * l.slope;  // lowest height of the ray from s on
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
            const int cell = cellTest(o, l, cx, cy, s, exit);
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

}  // namespace btf
