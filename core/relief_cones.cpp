// Relaxed cone ratios of a height grid.
// Policarpo & Oliveira 2008, "Relaxed Cone Stepping for Relief Mapping" (GPU Gems 3 ch. 18):
// thesis algorithm 1. Ecke 2012, thesis section 3.1.2, algorithm 2 (the corrected ratios) and
// fig. 3.4 (why algorithm 1 is not safe for shallow rays).
//
// The thesis works with a depth map (0 = top); here heights are 1 = top, so the thesis's
// depth(s, t) is 1 - height(s, t) and "depth(s', t') < depth(s, t)" reads "height(s') >
// height(s)". Ratios are (u, v) distance per height difference in [0, 1] height units
// (core/relief_map.h), clamped to 1.
#include "core/relief_cones.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>

namespace btf::relief {
namespace {

// Thesis algorithm 2, lines 7-8: does the surface fall away from the source at sample (x, y),
// seen along (di, dk)? A ray at any elevation passing just below the sample could then leave
// the solid there. The thesis compares with the height one texel further; the height half a
// texel further is compared too, because it catches a sample where the surface dips right
// behind it and rises again within the texel (a half step from a vertex always stays in the
// first triangle behind it, where the surface is linear, so it sees the immediate slope).
bool fallsAway(const Grid& g, int x, int y, int di, int dk) {
    const float len = std::sqrt(float(di * di + dk * dk));
    const float a = float(di) / len;
    const float b = float(dk) / len;
    // Both points lie in the cell around (x, y) in the quadrant of (a, b): (x, y) is its corner
    // (x0 or x0 + 1, y0 or y0 + 1) and |a|, |b| <= 1.
    const int x0 = a >= 0.0f ? x : x - 1;
    const int y0 = b >= 0.0f ? y : y - 1;
    const float h00 = g.atAny(x0, y0), h10 = g.atAny(x0 + 1, y0);
    const float h01 = g.atAny(x0, y0 + 1), h11 = g.atAny(x0 + 1, y0 + 1);
    const float here = g.atAny(x, y);
    const float fu = float(x - x0), fv = float(y - y0);  // local position of (x, y): 0 or 1
    return triangulated(h00, h10, h01, h11, fu + a, fv + b) < here ||
           triangulated(h00, h10, h01, h11, fu + 0.5f * a, fv + 0.5f * b) < here;
}

// The octant (0..7, octant o spans directions at angles [45 o, 45 (o + 1)] degrees from +u
// towards +v) of the direction (di, dk) != 0; a direction on a boundary gets either octant.
int octantOf(int di, int dk) {
    if (dk >= 0) {
        if (di > 0) return dk < di ? 0 : 1;
        return dk > -di ? 2 : 3;
    }
    if (di < 0) return -dk < -di ? 4 : 5;
    return -dk > di ? 6 : 7;
}

// For every sample, a bit per octant: set when fallsAway may be true for some direction in it.
// The test only looks at the cell around the sample in the direction's quadrant, where the
// surface is affine on each triangle, so along each test point's circle (radius 1 or 1/2) the
// height minus the sample's is c + p x + q y for the unit direction (x, y), on each arc inside
// one triangle. Its minimum over an octant's arc is at an end of the arc or at the direction
// (-p, -q) / |(p, q)| when that lies inside; each arc of an octant lies in one triangle, ends
// excepted, which lie on the diagonal where both triangles agree. A bit is set when that
// minimum is below a margin for rounding, so the mask never clears a direction that the exact
// test accepts: it only saves exact tests.
std::vector<uint8_t> fallsAwayMask(const Grid& g) {
    constexpr float kMargin = 1e-5f;  // >> float rounding of heights in [0, 1] (~1e-7)
    // Unit directions at 0, 45, ..., 360 degrees: the octants' ends.
    constexpr float kHalfRoot2 = 0.70710678f;
    constexpr float kEnds[9][2] = {
        {1, 0},  {kHalfRoot2, kHalfRoot2},   {0, 1},  {-kHalfRoot2, kHalfRoot2},
        {-1, 0}, {-kHalfRoot2, -kHalfRoot2}, {0, -1}, {kHalfRoot2, -kHalfRoot2},
        {1, 0}};
    std::vector<uint8_t> mask(size_t(g.w) * g.h, 0);
    tbb::parallel_for(0, g.h, [&](int k) {
        for (int i = 0; i < g.w; ++i) {
            const float here = g.at(i, k);
            uint8_t bits = 0;
            for (int o = 0; o < 8; ++o) {
                const int quadrant = o / 2;  // 0: (+,+), 1: (-,+), 2: (-,-), 3: (+,-)
                const int x0 = (quadrant == 1 || quadrant == 2) ? i - 1 : i;
                const int y0 = quadrant >= 2 ? k - 1 : k;
                const float h00 = g.atAny(x0, y0), h10 = g.atAny(x0 + 1, y0);
                const float h01 = g.atAny(x0, y0 + 1), h11 = g.atAny(x0 + 1, y0 + 1);
                const float fu0 = float(i - x0), fv0 = float(k - y0);
                const float* lo = kEnds[o];
                const float* hi = kEnds[o + 1];
                // Affine height on each triangle: h = base + du * fu + dv * fv.
                const float tri[2][3] = {{h00, h10 - h00, h11 - h10},   // fu >= fv
                                         {h00, h11 - h01, h01 - h00}};  // fu < fv
                bool falls = false;
                for (float step : {1.0f, 0.5f}) {
                    for (int t = 0; t < 2 && !falls; ++t) {
                        const float c = tri[t][0] + tri[t][1] * fu0 + tri[t][2] * fv0 - here;
                        const float p = step * tri[t][1], q = step * tri[t][2];
                        const float len = std::sqrt(p * p + q * q);
                        float dirs[3][2] = {{lo[0], lo[1]}, {hi[0], hi[1]}, {0.0f, 0.0f}};
                        int count = 2;
                        if (len > 0.0f) {
                            const float x = -p / len, y = -q / len;
                            // Strictly inside the octant (45 degrees < 180: two cross products).
                            if (lo[0] * y - lo[1] * x > 0.0f && x * hi[1] - y * hi[0] > 0.0f) {
                                dirs[2][0] = x;
                                dirs[2][1] = y;
                                count = 3;
                            }
                        }
                        for (int n = 0; n < count && !falls; ++n) {
                            const float fu = fu0 + step * dirs[n][0];
                            const float fv = fv0 + step * dirs[n][1];
                            // Only where the point lies on this triangle (or on the diagonal).
                            if ((fu >= fv) != (t == 0) && std::abs(fu - fv) > 1e-4f) continue;
                            falls = c + p * dirs[n][0] + q * dirs[n][1] < kMargin;
                        }
                    }
                }
                if (falls) bits |= uint8_t(1u << o);
            }
            mask[size_t(k) * g.w + i] = bits;
        }
    });
    return mask;
}

struct Spacing {
    float du, dv;
    float dist(int di, int dk) const {
        const float x = float(di) * du;
        const float y = float(dk) * dv;
        return std::sqrt(x * x + y * y);
    }
};

Spacing spacingOf(const Grid& g) {
    return {1.0f / float(g.tiled ? g.w : g.w - 1), 1.0f / float(g.tiled ? g.h : g.h - 1)};
}

// A sample of height hp at offset (di, dk) can limit the cone of the source with height hs
// when it is higher, gives a smaller ratio than found so far and falls away (thesis algorithm 2,
// lines 7-12). `mask` (optional): fallsAwayMask of the grid, to skip most exact tests.
// Returns whether it did lower min_ratio.
bool considerCorrected(const Grid& g, const Spacing& sp, int i, int k, float hs, int di, int dk,
                       float hp, float& min_ratio, const uint8_t* mask = nullptr) {
    if (hp <= hs) return false;
    const float x = float(di) * sp.du;
    const float y = float(dk) * sp.dv;
    const float reach = min_ratio * (hp - hs);
    if (x * x + y * y >= reach * reach) return false;  // cheap first test of ratio < min_ratio
    // The mask's bit before the ratio's square root and division: it rejects three in four
    // of the samples that pass the test above (stones), and every test must pass either way.
    if (mask) {
        int xs = i + di, ys = k + dk;
        if (g.tiled) {
            xs = ((xs % g.w) + g.w) % g.w;
            ys = ((ys % g.h) + g.h) % g.h;
        }
        if (!(mask[size_t(ys) * g.w + xs] >> octantOf(di, dk) & 1u)) return false;
    }
    const float ratio = std::sqrt(x * x + y * y) / (hp - hs);  // hp - hs > 0: finite
    if (!(ratio < min_ratio)) return false;
    if (!fallsAway(g, i + di, k + dk, di, dk)) return false;
    min_ratio = ratio;
    return true;
}

bool ringOutside(const Grid& g, int i, int k, int r) {
    return !g.tiled && i - r < 0 && i + r > g.w - 1 && k - r < 0 && k + r > g.h - 1;
}

// Thesis algorithm 2 as written, every texel of every square ring (Chebyshev radius r) while
// r * spacing < (1 - hs) * min_ratio: a ring sample is at least r * spacing away and at most
// 1 - hs higher, so no sample beyond can give a smaller ratio ("radius / width < depth *
// minratio", depth = 1 - height here).
float correctedPlain(const Grid& g, int i, int k) {
    const Spacing sp = spacingOf(g);
    const float min_spacing = std::min(sp.du, sp.dv);
    const float hs = g.at(i, k);
    float min_ratio = 1.0f;
    for (int r = 1; float(r) * min_spacing < (1.0f - hs) * min_ratio; ++r) {
        if (ringOutside(g, i, k, r)) break;
        for (int dk = -r; dk <= r; ++dk) {
            const bool edge_row = dk == -r || dk == r;
            for (int di = -r; di <= r; di += edge_row ? 1 : 2 * r) {
                if (!g.tiled && (i + di < 0 || i + di >= g.w || k + dk < 0 || k + dk >= g.h))
                    continue;
                considerCorrected(g, sp, i, k, hs, di, dk, g.atAny(i + di, k + dk), min_ratio);
            }
        }
    }
    return min_ratio;
}

// Thesis algorithm 1 (Policarpo & Oliveira 2008): for every destination sample D, the ray from
// the top of the source column through D is followed beyond D in half-texel steps to the first
// point above the surface; that exit point limits the cone when it is above the source.
float originalPlain(const Grid& g, int i, int k) {
    const Spacing sp = spacingOf(g);
    const float hs = g.at(i, k);
    float min_ratio = 1.0f;
    // Tiled: one periodic copy of every sample, the nearest offsets.
    const int di_lo = g.tiled ? -(g.w / 2) : -i;
    const int di_hi = g.tiled ? g.w - 1 - g.w / 2 : g.w - 1 - i;
    const int dk_lo = g.tiled ? -(g.h / 2) : -k;
    const int dk_hi = g.tiled ? g.h - 1 - g.h / 2 : g.h - 1 - k;
    const float max_travel = float(g.w + g.h);  // texels; far beyond any useful exit
    constexpr float kStep = 0.5f;               // texels along the ray (original: fixed steps)
    for (int dk = dk_lo; dk <= dk_hi; ++dk) {
        for (int di = di_lo; di <= di_hi; ++di) {
            if (di == 0 && dk == 0) continue;
            const float hd = g.atAny(i + di, k + dk);
            const float len = std::sqrt(float(di * di + dk * dk));  // >= 1
            const float a = float(di) / len;
            const float b = float(dk) / len;
            const float drop = (1.0f - hd) / len;  // height lost per texel travelled
            for (float s = kStep; s <= max_travel; s += kStep) {
                const float z = hd - s * drop;
                // The ray only descends: an exit at or below the source cannot limit it.
                if (z <= hs) break;
                const float x = float(i) + a * (len + s);
                const float y = float(k) + b * (len + s);
                if (!g.tiled && (x < 0.0f || x > float(g.w - 1) || y < 0.0f || y > float(g.h - 1)))
                    break;
                const float du = a * (len + s) * sp.du;
                const float dv = b * (len + s) * sp.dv;
                const float dist = std::sqrt(du * du + dv * dv);
                // Further exits are further away and lower: they give larger ratios.
                if (dist >= min_ratio * (z - hs)) break;
                if (z > heightTexel(g, x, y)) {
                    min_ratio = dist / (z - hs);  // z - hs > 0: finite
                    break;
                }
            }
        }
    }
    return min_ratio;
}

// Octant-masked max quadtree: node (level l, bx, by) covers samples [bx 2^l, (bx + 1) 2^l) x
// [by 2^l, (by + 1) 2^l) and keeps, per octant o, the highest sample whose fallsAwayMask bit o
// is set (-1 if none, below every height).
class OctantTree {
public:
    OctantTree(const Grid& g, const std::vector<uint8_t>& mask) {
        int w = g.w, h = g.h;
        std::vector<std::array<float, 8>> base(size_t(w) * h);
        for (int k = 0; k < h; ++k) {
            for (int i = 0; i < w; ++i) {
                const uint8_t bits = mask[size_t(k) * w + i];
                for (int o = 0; o < 8; ++o)
                    base[size_t(k) * w + i][o] = bits >> o & 1u ? g.at(i, k) : -1.0f;
            }
        }
        dims_.push_back({w, h});
        levels_.push_back(std::move(base));
        while (w > 1 || h > 1) {
            const int nw = (w + 1) / 2, nh = (h + 1) / 2;
            const auto& prev = levels_.back();
            std::vector<std::array<float, 8>> next(size_t(nw) * nh);
            for (int y = 0; y < nh; ++y) {
                for (int x = 0; x < nw; ++x) {
                    std::array<float, 8> m;
                    m.fill(-1.0f);
                    for (int yy = 2 * y; yy < std::min(2 * y + 2, h); ++yy)
                        for (int xx = 2 * x; xx < std::min(2 * x + 2, w); ++xx)
                            for (int o = 0; o < 8; ++o)
                                m[o] = std::max(m[o], prev[size_t(yy) * w + xx][o]);
                    next[size_t(y) * nw + x] = m;
                }
            }
            levels_.push_back(std::move(next));
            dims_.push_back({nw, nh});
            w = nw;
            h = nh;
        }
    }
    int top() const { return int(levels_.size()) - 1; }
    const std::array<float, 8>& node(int l, int bx, int by) const {
        return levels_[l][size_t(by) * dims_[l][0] + bx];
    }
    int width(int l) const { return dims_[l][0]; }
    int height(int l) const { return dims_[l][1]; }

private:
    std::vector<std::vector<std::array<float, 8>>> levels_;
    std::vector<std::array<int, 2>> dims_;
};

// Octants whose closed sector meets the box of offsets [x0, x1] x [y0, y1] from the source.
unsigned octantsOfBox(int x0, int x1, int y0, int y1) {
    unsigned bits = 0;
    // Sector 0: 0 <= dy <= dx; the others by symmetry (swap axes, flip signs).
    // Is there a point with 0 <= b <= a, a in [.., a1], b in [b0, b1]? Take the largest a and
    // the smallest b >= 0.
    const auto meets = [](int, int a1, int b0, int b1) { return b1 >= 0 && a1 >= std::max(b0, 0); };
    if (meets(x0, x1, y0, y1)) bits |= 1u << 0;
    if (meets(y0, y1, x0, x1)) bits |= 1u << 1;
    if (meets(y0, y1, -x1, -x0)) bits |= 1u << 2;
    if (meets(-x1, -x0, y0, y1)) bits |= 1u << 3;
    if (meets(-x1, -x0, -y1, -y0)) bits |= 1u << 4;
    if (meets(-y1, -y0, -x1, -x0)) bits |= 1u << 5;
    if (meets(-y1, -y0, x0, x1)) bits |= 1u << 6;
    if (meets(x0, x1, -y1, -y0)) bits |= 1u << 7;
    return bits;
}

// Thesis algorithm 2 with the same result as correctedPlain, searched best first instead of
// ring by ring. The result is the minimum of dist / (hp - hs) over the samples that are higher
// than the source and fall away from it; a quadtree node whose highest such sample (for the
// octants it spans as seen from the source) at its nearest point cannot beat the smallest
// ratio found so far is skipped whole, and children are visited nearest-bound first. This
// visits every sample the thesis's rings would use that could lower the ratio (the rings'
// bound radius / width < (1 - height) * minratio holds for every sample that can), so the
// minimum is the same. Tiled maps search the 3 x 3 periodic copies around the map: a cone
// ratio <= 1 never reaches further than one period.
class CorrectedSearch {
public:
    explicit CorrectedSearch(const Grid& g)
        : g_(g), sp_(spacingOf(g)), mask_(fallsAwayMask(g)), tree_(g, mask_) {}

    // Cone ratio of sample (i, k). `hint` (in/out): a sample that limited a nearby cone (the
    // previous one in a row), tried first: a small ratio found early prunes most of the
    // search, and trying an extra sample cannot change the minimum. x < 0: none.
    float ratio(int i, int k, glm::ivec2& hint) const {
        State st{i, k, g_.at(i, k), 1.0f, glm::ivec2(-1)};
        if (hint.x >= 0) {
            int di = hint.x - i, dk = hint.y - k;
            if (g_.tiled) {
                di = wrap(di + g_.w / 2, g_.w) - g_.w / 2;
                dk = wrap(dk + g_.h / 2, g_.h) - g_.h / 2;
            }
            if ((di != 0 || dk != 0) &&
                considerCorrected(g_, sp_, i, k, st.hs, di, dk, g_.atAny(i + di, k + dk),
                                  st.min_ratio, mask_.data()))
                st.best = hint;
        }
        const int t = tree_.top();
        if (g_.tiled) {
            for (int cy = -1; cy <= 1; ++cy)
                for (int cx = -1; cx <= 1; ++cx)
                    visit(st, node(st, t, 0, 0, cx * g_.w, cy * g_.h), cx * g_.w, cy * g_.h);
        } else {
            visit(st, node(st, t, 0, 0, 0, 0), 0, 0);
        }
        hint = st.best;
        return st.min_ratio;
    }

private:
    struct State {
        int i, k;
        float hs;
        float min_ratio;
        glm::ivec2 best;
    };
    static int wrap(int x, int n) { return x >= 0 && x < n ? x : ((x % n) + n) % n; }

    // A node of the copy shifted by (sx, sy) samples, with the distance from the source to
    // its nearest point (squared) and its highest sample that may fall away from the source.
    struct Node {
        int l, bx, by;
        float d2, top;
    };

    // The top is first the node's highest sample of any octant: a node that cannot limit
    // with it cannot with its octants' (at most that), and their work is skipped.
    Node node(const State& st, int l, int bx, int by, int sx, int sy) const {
        const int x0 = (bx << l) + sx - st.i, x1 = std::min(((bx + 1) << l), g_.w) - 1 + sx - st.i;
        const int y0 = (by << l) + sy - st.k, y1 = std::min(((by + 1) << l), g_.h) - 1 + sy - st.k;
        const int gx = x0 > 0 ? x0 : (x1 < 0 ? -x1 : 0);
        const int gy = y0 > 0 ? y0 : (y1 < 0 ? -y1 : 0);
        const float dx = float(gx) * sp_.du, dy = float(gy) * sp_.dv;
        const std::array<float, 8>& m = tree_.node(l, bx, by);
        Node n{l, bx, by, dx * dx + dy * dy, highest(m)};
        if (!mayLimit(st, n)) return n;
        const unsigned bits = octantsOfBox(x0, x1, y0, y1);
        n.top = -1.0f;
        for (int o = 0; o < 8; ++o)
            if (bits >> o & 1u) n.top = std::max(n.top, m[o]);
        return n;
    }

    // The largest of a node's octant tops (their maximum as std::max_element finds it:
    // the tops are heights or -1, never NaN), two halves of 4 at a time.
    static float highest(const std::array<float, 8>& m) {
        typedef float V4 __attribute__((vector_size(16)));
        V4 a, b;
        std::memcpy(&a, m.data(), sizeof a);
        std::memcpy(&b, m.data() + 4, sizeof b);
        const V4 c = a < b ? b : a;
        return std::max(std::max(c[0], c[1]), std::max(c[2], c[3]));
    }

    // Whether the node may hold a sample that lowers min_ratio: dist / (top - hs) < min_ratio
    // at its nearest point.
    static bool mayLimit(const State& st, const Node& n) {
        if (!(n.top > st.hs)) return false;
        const float reach = st.min_ratio * (n.top - st.hs);
        return n.d2 < reach * reach;
    }

    void visit(State& st, const Node& nd, int sx, int sy) const {
        if (!mayLimit(st, nd)) return;  // checked again: min_ratio may have dropped since
        constexpr int kLeafLevel = 2;   // 4 x 4 samples: cheaper to test than to subdivide
        if (nd.l <= kLeafLevel) {
            const int x0 = (nd.bx << nd.l), x1 = std::min((nd.bx + 1) << nd.l, g_.w) - 1;
            const int y0 = (nd.by << nd.l), y1 = std::min((nd.by + 1) << nd.l, g_.h) - 1;
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    const int di = x + sx - st.i, dk = y + sy - st.k;
                    if (di == 0 && dk == 0) continue;
                    if (considerCorrected(g_, sp_, st.i, st.k, st.hs, di, dk, g_.at(x, y),
                                          st.min_ratio, mask_.data()))
                        st.best = {x, y};
                }
            return;
        }
        // Children that may limit, smallest ratio bound d2 / (top - hs)^2 first.
        Node c[4];
        float key[4];
        int n = 0;
        for (int cy = 0; cy < 2; ++cy) {
            for (int cx = 0; cx < 2; ++cx) {
                const int bx = 2 * nd.bx + cx, by = 2 * nd.by + cy;
                if (bx >= tree_.width(nd.l - 1) || by >= tree_.height(nd.l - 1)) continue;
                const Node child = node(st, nd.l - 1, bx, by, sx, sy);
                if (!mayLimit(st, child)) continue;
                key[n] = child.d2 / ((child.top - st.hs) * (child.top - st.hs));  // top > hs
                c[n++] = child;
            }
        }
        for (int a = 1; a < n; ++a) {  // at most 4: insertion sort
            for (int b = a; b > 0 && key[b] < key[b - 1]; --b) {
                std::swap(c[b], c[b - 1]);
                std::swap(key[b], key[b - 1]);
            }
        }
        for (int q = 0; q < n; ++q) visit(st, c[q], sx, sy);
    }

    const Grid& g_;
    Spacing sp_;
    std::vector<uint8_t> mask_;
    OctantTree tree_;
};

}  // namespace

std::vector<float> coneRatios(const Grid& g, ConeAlgorithm algorithm) {
    std::vector<float> ratios(size_t(g.w) * g.h);
    std::optional<CorrectedSearch> search;
    if (algorithm == ConeAlgorithm::Corrected) search.emplace(g);
    tbb::parallel_for(tbb::blocked_range<int>(0, g.h), [&](const tbb::blocked_range<int>& rows) {
        for (int k = rows.begin(); k != rows.end(); ++k) {
            glm::ivec2 hint(-1);
            for (int i = 0; i < g.w; ++i)
                ratios[size_t(k) * g.w + i] =
                    search ? search->ratio(i, k, hint) : originalPlain(g, i, k);
        }
    });
    return ratios;
}

float plainConeRatio(const Grid& g, ConeAlgorithm algorithm, int i, int k) {
    return algorithm == ConeAlgorithm::Original ? originalPlain(g, i, k) : correctedPlain(g, i, k);
}

}  // namespace btf::relief
