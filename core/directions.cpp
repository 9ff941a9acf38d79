// The 81-direction set and its lookups (thesis table 3.2a, sections 4.1.1 and 4.1.4).
//
// Interpolation (nearestThree) uses a fixed triangulation of the 81 points, built once:
//   - a fan from the pole (ring 0) to ring 1,
//   - a strip between each pair of consecutive rings, zipped around in phi, each step
//     taking the shorter of the two possible new edges (a Delaunay-like choice that keeps
//     the triangles well shaped),
//   - beyond the outer ring's polygon (the horizon band, theta up to 90 degrees, where no
//     ring lies above) the query is projected along its meridian onto the outer polygon's
//     edge, so it gets that edge's two-vertex weights.
// Triangle edges are great-circle arcs, so the triangles tile the cap bounded by the outer
// ring's polygon without gaps or overlaps.
//
// Weights are gnomonic (planar) barycentrics: the ray from the origin through the query
// meets the plane of the triangle's three unit vectors at a point whose planar barycentric
// coordinates are the weights. So sum(w_i * v_i) is parallel to the query (normalized, it
// reproduces it exactly), the weights are non-negative exactly inside the spherical
// triangle, and on a shared edge they depend on the edge's two vertices only, which makes
// the interpolation continuous across edges. They cost one 3 x 3 matrix-vector product per
// candidate triangle, cheaper than spherical (area) barycentrics and just as seamless.
#include "core/directions.h"

#include "core/error.h"
#include "core/math.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace btf {
namespace {

constexpr float kTwoPi = 2.0f * kPi;
constexpr double kPiDouble = 3.14159265358979323846;
constexpr int kOuterRing = kThetaRingCount - 1;
// Strips between consecutive rings; strip 0 is the pole fan.
constexpr int kStripCount = kThetaRingCount - 1;
// Azimuth bins of the candidate lists (1 degree each, so a bin meets only a few triangles).
constexpr int kPhiBins = 360;
constexpr int kMaxCandidates = 8;

struct Triangle {
    std::array<int, 3> index;
    glm::mat3 to_coefficients;  // q -> c with q = c0 v0 + c1 v1 + c2 v2
};

struct CandidateList {
    std::array<std::uint8_t, kMaxCandidates> triangle{};
    int count = 0;
};

struct Tables {
    std::array<Direction, kDirectionCount> directions;
    std::array<glm::vec3, kDirectionCount> vectors;
    std::array<int, kThetaRingCount> ring_start;
    std::array<float, kThetaRingCount> ring_theta;  // radians
    std::vector<Triangle> triangles;
    // candidates[strip][bin]: triangles of that strip whose azimuth range meets that bin.
    std::array<std::array<CandidateList, kPhiBins>, kStripCount> candidates;
    // For each edge (i, i + 1) of the outer ring: the third vertex of its triangle.
    std::array<int, 24> outer_apex{};
};

constexpr int ringStart(int ring) {
    int start = 0;
    for (int k = 0; k < ring; ++k) start += kRingPhiCount[size_t(k)];
    return start;
}
static_assert(ringStart(kThetaRingCount) == kDirectionCount, "ring counts must sum to 81");
static_assert(kRingPhiCount[kOuterRing] == 24, "outer_apex is sized for the outer ring");

// phi wrapped into [0, 2 pi); a non-finite phi (which would index out of range) becomes 0.
float wrapPhi(float phi) {
    if (!std::isfinite(phi)) return 0.0f;
    phi -= kTwoPi * std::floor(phi / kTwoPi);
    // Rounding can land exactly on 2 pi (tiny negative input) or, for huge input, outside.
    if (!(phi >= 0.0f && phi < kTwoPi)) phi = 0.0f;
    return phi;
}

// theta clamped to [0, pi/2]; NaN becomes 0 so lookups always return a defined answer.
float clampTheta(float theta) {
    if (!(theta > 0.0f)) return 0.0f;
    return std::min(theta, 0.5f * kPi);
}

void addTriangle(Tables& t, int strip, int a, int b, int c) {
    const glm::dvec3 va(t.vectors[size_t(a)]), vb(t.vectors[size_t(b)]), vc(t.vectors[size_t(c)]);
    const glm::dmat3 m(va, vb, vc);  // columns
    // Counter-clockwise seen from above; the zipper below is built to guarantee it, and a
    // folded triangle would break the tiling, so refuse it loudly.
    if (glm::determinant(m) <= 1e-9) {
        throw Error("direction triangulation: degenerate triangle " + std::to_string(a) + "," +
                    std::to_string(b) + "," + std::to_string(c));
    }
    const int id = int(t.triangles.size());
    t.triangles.push_back({{a, b, c}, glm::mat3(glm::inverse(m))});

    // Azimuth range of the triangle: the span of its non-pole vertices' azimuths (the xy
    // projection of the triangle does not contain the pole except as a vertex).
    float base = -1.0f, lo = 0.0f, hi = 0.0f;
    for (int v : {a, b, c}) {
        if (v == 0) continue;  // the pole has no azimuth
        const float phi = t.directions[size_t(v)].phi;
        if (base < 0.0f) base = phi;
        float offset = phi - base;
        if (offset > kPi) offset -= kTwoPi;
        if (offset < -kPi) offset += kTwoPi;
        lo = std::min(lo, offset);
        hi = std::max(hi, offset);
    }
    // A small margin so that float rounding at a bin border cannot drop a candidate.
    constexpr float kMargin = 1e-3f;
    const float bin_width = kTwoPi / kPhiBins;
    const int first = int(std::floor((base + lo - kMargin) / bin_width));
    const int last = int(std::floor((base + hi + kMargin) / bin_width));
    for (int bin = first; bin <= last; ++bin) {
        CandidateList& list = t.candidates[size_t(strip)][size_t((bin + kPhiBins) % kPhiBins)];
        if (list.count == kMaxCandidates) throw Error("direction triangulation: bin overflow");
        list.triangle[size_t(list.count++)] = std::uint8_t(id);
    }
}

// Zips ring `inner` to ring `inner + 1` into a strip of triangles.
void addStrip(Tables& t, int inner) {
    const int outer = inner + 1;
    const int n_in = kRingPhiCount[size_t(inner)], n_out = kRingPhiCount[size_t(outer)];
    const int s_in = t.ring_start[size_t(inner)], s_out = t.ring_start[size_t(outer)];
    auto in = [&](int i) { return s_in + i % n_in; };
    auto out = [&](int j) { return s_out + j % n_out; };
    int i = 0, j = 0;
    while (i < n_in || j < n_out) {
        bool advance_inner;
        if (i == n_in) {
            advance_inner = false;
        } else if (j == n_out) {
            advance_inner = true;
        } else {
            // Take the shorter new edge (larger cosine).
            const float cos_inner =
                glm::dot(t.vectors[size_t(in(i + 1))], t.vectors[size_t(out(j))]);
            const float cos_outer =
                glm::dot(t.vectors[size_t(in(i))], t.vectors[size_t(out(j + 1))]);
            advance_inner = cos_inner >= cos_outer;
        }
        if (advance_inner) {
            addTriangle(t, inner, in(i), out(j), in(i + 1));
            ++i;
        } else {
            addTriangle(t, inner, in(i), out(j), out(j + 1));
            if (outer == kOuterRing) t.outer_apex[size_t(j % n_out)] = in(i);
            ++j;
        }
    }
}

Tables buildTables() {
    Tables t;
    for (int k = 0; k < kThetaRingCount; ++k) {
        t.ring_start[size_t(k)] = ringStart(k);
        const int n = kRingPhiCount[size_t(k)];
        for (int j = 0; j < n; ++j) {
            const size_t index = size_t(t.ring_start[size_t(k)] + j);
            const double theta = double(kRingThetaDegrees[size_t(k)]) * (kPiDouble / 180.0);
            const double phi = 2.0 * kPiDouble * j / n;
            t.directions[index] = {float(theta), float(phi)};
            // The same rounding as the directions' own theta, so a query at a ring's theta
            // falls on that ring.
            t.ring_theta[size_t(k)] = float(theta);
            // Vectors in double, rounded once, so they are unit to float precision.
            t.vectors[index] =
                glm::vec3(float(std::sin(theta) * std::cos(phi)),
                          float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)));
        }
    }
    // Pole fan.
    for (int j = 0; j < kRingPhiCount[1]; ++j) {
        addTriangle(t, 0, 0, 1 + j, 1 + (j + 1) % kRingPhiCount[1]);
    }
    for (int k = 1; k < kOuterRing; ++k) addStrip(t, k);
    // Every strip spans all azimuths, so every bin must list a triangle; nearestThree relies
    // on it.
    for (const auto& strip : t.candidates) {
        for (const CandidateList& list : strip) {
            if (list.count == 0) throw Error("direction triangulation: empty azimuth bin");
        }
    }
    return t;
}

const Tables& tables() {
    static const Tables t = buildTables();  // thread-safe one-time initialization (C++11)
    return t;
}

// Weights of triangle `id` for q, unclamped; returns the smallest (the containment score).
float triangleWeights(const Tables& t, int id, const glm::vec3& q, glm::vec3& weight) {
    const glm::vec3 c = t.triangles[size_t(id)].to_coefficients * q;
    const float sum = c.x + c.y + c.z;
    // Far triangles can give sum <= 0 (q behind their plane): never a containing one.
    if (!(sum > 1e-12f)) return -1e30f;
    weight = c / sum;
    return std::min(weight.x, std::min(weight.y, weight.z));
}

DirectionTriple horizonTriple(const Tables& t, float phi) {
    // Meridian of phi meets the outer polygon's edge (i, i + 1) at the chord point
    // (1 - s) v_i + s v_{i+1}, s = sin(phi - phi_i) / (sin(phi - phi_i) + sin(phi_{i+1} - phi)),
    // whose weights are (1 - s, s): the same as the inside weights on that edge.
    const int n = kRingPhiCount[kOuterRing];
    const float step = kTwoPi / float(n);
    const int i = std::min(int(phi / step), n - 1);
    const float a = std::sin(phi - float(i) * step);
    const float b = std::sin(float(i + 1) * step - phi);
    // a, b >= 0 within the edge's azimuth range; clamp away rounding, and the sum is at least
    // sin(step) > 0 so the division is safe.
    const float s = std::clamp(a / std::max(a + b, 1e-6f), 0.0f, 1.0f);
    const int start = t.ring_start[kOuterRing];
    return {{start + i, start + (i + 1) % n, t.outer_apex[size_t(i)]}, {1.0f - s, s, 0.0f}};
}

}  // namespace

glm::vec3 Direction::vector() const {
    return sphericalDirection(theta, phi);
}

Direction direction(int index) {
    if (index < 0 || index >= kDirectionCount) {
        throw Error("direction index " + std::to_string(index) + " out of range [0, 81)");
    }
    return tables().directions[size_t(index)];
}

const std::array<Direction, kDirectionCount>& directions() {
    return tables().directions;
}

int nearestDirection(float theta, float phi) {
    phi = wrapPhi(phi);
    return glsl::nearestOnRings(sphericalDirection(clampTheta(theta), phi), phi);
}

int nearestDirection(const glm::vec3& w) {
    // Scaling w does not change the argmax, so w need not be unit. Vertical or non-finite
    // w: any azimuth serves (the ring points then tie or compare false).
    return glsl::nearestDirection(w);
}

DirectionTriple nearestThree(float theta, float phi) {
    const Tables& t = tables();
    theta = clampTheta(theta);
    phi = wrapPhi(phi);
    const glm::vec3 q = sphericalDirection(theta, phi);

    // Ring interval: theta_k <= theta < theta_{k+1}. Each ring's polygon lies at or inside its
    // theta (great arcs bow towards the pole), so q lies in strip k or strip k + 1.
    int ring = 0;
    while (ring < kOuterRing && theta >= t.ring_theta[size_t(ring + 1)]) ++ring;

    if (ring >= kOuterRing - 1) {
        // Beyond the outer polygon (or on it, at a vertex): the horizon band.
        const int n = kRingPhiCount[kOuterRing];
        const int i = std::min(int(phi / (kTwoPi / float(n))), n - 1);
        const glm::vec3& va = t.vectors[size_t(t.ring_start[kOuterRing] + i)];
        const glm::vec3& vb = t.vectors[size_t(t.ring_start[kOuterRing] + (i + 1) % n)];
        if (ring == kOuterRing || glm::dot(q, glm::cross(va, vb)) < 0.0f) {
            return horizonTriple(t, phi);
        }
    }

    const int bin = std::min(int(phi * (float(kPhiBins) / kTwoPi)), kPhiBins - 1);
    int best = -1;
    float best_score = -3e38f;  // below triangleWeights' rejection score, so a bin's first
                                // candidate is always taken
    glm::vec3 best_weight(0.0f);
    const int last_strip = std::min(ring + 1, kStripCount - 1);
    for (int strip = ring; strip <= last_strip; ++strip) {
        const CandidateList& list = t.candidates[size_t(strip)][size_t(bin)];
        for (int c = 0; c < list.count; ++c) {
            glm::vec3 weight;
            const int id = list.triangle[size_t(c)];
            const float score = triangleWeights(t, id, q, weight);
            if (score > best_score) {
                best_score = score;
                best = id;
                best_weight = weight;
            }
        }
    }
    // q lies inside `best` up to rounding: clamp the rounding negatives so the weights are
    // valid, and renormalize (the largest weight is at least 1/3, so the sum is positive).
    best_weight = glm::max(best_weight, glm::vec3(0.0f));
    best_weight /= best_weight.x + best_weight.y + best_weight.z;
    const Triangle& tri = t.triangles[size_t(best)];
    return {tri.index, {best_weight.x, best_weight.y, best_weight.z}};
}

Image buildIndexMap(int width, int height) {
    if (width < 1 || height < 1) {
        throw Error("index map size " + std::to_string(width) + "x" + std::to_string(height) +
                    " must be at least 1x1");
    }
    Image map(width, height, 6);
    for (int y = 0; y < height; ++y) {
        const float theta = (float(y) + 0.5f) / float(height) * (0.5f * kPi);
        for (int x = 0; x < width; ++x) {
            const float phi = (float(x) + 0.5f) / float(width) * kTwoPi;
            const DirectionTriple triple = nearestThree(theta, phi);
            float* texel = map.texel(x, y);
            for (int k = 0; k < 3; ++k) {
                texel[k] = float(triple.index[size_t(k)]);
                texel[3 + k] = triple.weight[size_t(k)];
            }
        }
    }
    return map;
}

}  // namespace btf
