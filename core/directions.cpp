// Direction sets and their lookups (thesis table 3.2a, sections 4.1.1 and 4.1.4).
//
// Interpolation (nearestThree) uses a fixed triangulation of the set's points, built once
// per set:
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
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace btf {

// Azimuth bins of the candidate lists (1 degree each, so a bin meets only a few triangles).
constexpr int kPhiBins = 360;
constexpr int kMaxCandidates = 8;

struct DirectionTriangle {
    std::array<int, 3> index;
    glm::mat3 to_coefficients;  // q -> c with q = c0 v0 + c1 v1 + c2 v2
};

struct CandidateList {
    std::array<std::uint16_t, kMaxCandidates> triangle{};
    int count = 0;
};

struct DirectionTables {
    std::string name;
    std::vector<DirectionRing> rings;
    std::vector<Direction> directions;
    std::vector<glm::vec3> vectors;
    std::vector<int> ring_start;
    std::vector<float> ring_theta;   // radians
    std::vector<float> ring_offset;  // radians
    std::vector<DirectionTriangle> triangles;
    // candidates[strip][bin]: triangles of that strip (strip 0 the pole fan, strip k between
    // rings k and k + 1) whose azimuth range meets that bin.
    std::vector<std::array<CandidateList, kPhiBins>> candidates;
    // For each edge (i, i + 1) of the outer ring: the third vertex of its triangle.
    std::vector<int> outer_apex;
    glsl::DirectionRings shader{};

    int outerRing() const { return int(rings.size()) - 1; }
    int stripCount() const { return int(rings.size()) - 1; }
};

namespace {

constexpr float kTwoPi = 2.0f * kPi;
constexpr double kPiDouble = 3.14159265358979323846;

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

void addTriangle(DirectionTables& t, int strip, int a, int b, int c) {
    const glm::dvec3 va(t.vectors[size_t(a)]), vb(t.vectors[size_t(b)]), vc(t.vectors[size_t(c)]);
    const glm::dmat3 m(va, vb, vc);  // columns
    // Counter-clockwise seen from above; the zipper below is built to guarantee it, and a
    // folded triangle would break the tiling, so refuse it loudly.
    if (glm::determinant(m) <= 1e-9) {
        throw Error("direction set " + t.name + ": degenerate triangle " + std::to_string(a) + "," +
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
        if (list.count == kMaxCandidates) {
            throw Error("direction set " + t.name + ": too many triangles in one azimuth bin");
        }
        list.triangle[size_t(list.count++)] = std::uint16_t(id);
    }
}

// Zips ring `inner` to ring `inner + 1` into a strip of triangles.
void addStrip(DirectionTables& t, int inner) {
    const int outer = inner + 1;
    const int n_in = t.rings[size_t(inner)].phi_count, n_out = t.rings[size_t(outer)].phi_count;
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
            if (outer == t.outerRing()) t.outer_apex[size_t(j % n_out)] = in(i);
            ++j;
        }
    }
}

std::string setError(const std::string& name, const std::string& what) {
    return "direction set " + name + ": " + what;
}

// The rules the triangulation and the lookups rely on (see DirectionSet's constructor).
void checkRings(const std::string& name, const std::vector<DirectionRing>& rings) {
    if (rings.size() < 2 || rings.size() > size_t(kMaxDirectionRings))
        throw Error(setError(name, "needs 2.." + std::to_string(kMaxDirectionRings) + " rings"));
    if (rings[0].theta_degrees != 0.0f || rings[0].phi_count != 1 ||
        rings[0].phi_offset_degrees != 0.0f)
        throw Error(setError(name, "ring 0 must be the one direction at theta 0"));
    int count = 0;
    for (size_t k = 0; k < rings.size(); ++k) {
        const DirectionRing& r = rings[k];
        const std::string ring = "ring " + std::to_string(k);
        if (!std::isfinite(r.theta_degrees) || !std::isfinite(r.phi_offset_degrees))
            throw Error(setError(name, ring + " has a non-finite angle"));
        if (k > 0 && !(r.theta_degrees > rings[k - 1].theta_degrees && r.theta_degrees < 90.0f))
            throw Error(setError(name, ring + ": theta must rise and stay below 90 degrees"));
        if (k > 0 && r.phi_count < 3)
            throw Error(setError(name, ring + " needs at least 3 phi steps"));
        if (!(r.phi_offset_degrees >= 0.0f && r.phi_offset_degrees * float(r.phi_count) < 360.0f))
            throw Error(setError(name, ring + ": the phi offset must lie in [0, one step)"));
        count += r.phi_count;
        if (count > kMaxDirections)
            throw Error(
                setError(name, "more than " + std::to_string(kMaxDirections) + " directions"));
    }
    // The lookup searches the strips on both sides of the query's ring interval only, so a
    // ring's polygon (its edges bow towards the pole) must stay above the ring inside it.
    for (size_t k = 2; k < rings.size(); ++k) {
        const double theta = double(rings[k].theta_degrees) * (kPiDouble / 180.0);
        const double half = kPiDouble / rings[k].phi_count;
        const double mid = std::atan(std::tan(theta) * std::cos(half));
        if (!(mid > double(rings[k - 1].theta_degrees) * (kPiDouble / 180.0)))
            throw Error(setError(
                name, "ring " + std::to_string(k) + "'s polygon dips below the ring inside it"));
    }
}

void placeDirections(DirectionTables& t) {
    int start = 0;
    for (size_t k = 0; k < t.rings.size(); ++k) {
        const DirectionRing& r = t.rings[k];
        t.ring_start.push_back(start);
        const double theta = double(r.theta_degrees) * (kPiDouble / 180.0);
        const double offset = double(r.phi_offset_degrees) * (kPiDouble / 180.0);
        // The same rounding as the directions' own theta, so a query at a ring's theta falls
        // on that ring.
        t.ring_theta.push_back(float(theta));
        t.ring_offset.push_back(float(offset));
        for (int j = 0; j < r.phi_count; ++j) {
            const double phi = offset + 2.0 * kPiDouble * j / r.phi_count;
            t.directions.push_back({float(theta), float(phi)});
            // Vectors in double, rounded once, so they are unit to float precision.
            t.vectors.push_back(glm::vec3(float(std::sin(theta) * std::cos(phi)),
                                          float(std::sin(theta) * std::sin(phi)),
                                          float(std::cos(theta))));
        }
        // The shaders' ring: float angles, as directions.glsl computes its points.
        t.shader.ring[k] = glsl::vec4(r.theta_degrees * glsl::kDegree, float(r.phi_count),
                                      r.phi_offset_degrees * glsl::kDegree, float(start));
        start += r.phi_count;
    }
    t.shader.shape = glsl::ivec4(int(t.rings.size()), start, 0, 0);
}

std::shared_ptr<const DirectionTables> buildTables(std::string name,
                                                   std::vector<DirectionRing> rings) {
    checkRings(name, rings);
    auto t = std::make_shared<DirectionTables>();
    t->name = std::move(name);
    t->rings = std::move(rings);
    placeDirections(*t);
    t->candidates.resize(size_t(t->stripCount()));
    t->outer_apex.assign(size_t(t->rings.back().phi_count), 0);
    // Pole fan.
    const int n1 = t->rings[1].phi_count;
    for (int j = 0; j < n1; ++j) addTriangle(*t, 0, 0, 1 + j, 1 + (j + 1) % n1);
    for (int k = 1; k < t->outerRing(); ++k) addStrip(*t, k);
    // Every strip spans all azimuths, so every bin must list a triangle; nearestThree relies
    // on it.
    for (const auto& strip : t->candidates) {
        for (const CandidateList& list : strip) {
            if (list.count == 0) throw Error(setError(t->name, "an azimuth bin is empty"));
        }
    }
    return t;
}

// Weights of triangle `id` for q, unclamped; returns the smallest (the containment score).
float triangleWeights(const DirectionTables& t, int id, const glm::vec3& q, glm::vec3& weight) {
    const glm::vec3 c = t.triangles[size_t(id)].to_coefficients * q;
    const float sum = c.x + c.y + c.z;
    // Far triangles can give sum <= 0 (q behind their plane): never a containing one.
    if (!(sum > 1e-12f)) return -1e30f;
    weight = c / sum;
    return std::min(weight.x, std::min(weight.y, weight.z));
}

// The outer ring's edge (i, i + 1) whose azimuth range holds phi, and phi's azimuth from the
// ring's first point, in [0, 2 pi).
int outerEdge(const DirectionTables& t, float phi, float& local) {
    const int n = t.rings.back().phi_count;
    local = phi - t.ring_offset.back();
    if (local < 0.0f) local += kTwoPi;
    return std::min(int(local / (kTwoPi / float(n))), n - 1);
}

DirectionTriple horizonTriple(const DirectionTables& t, float phi) {
    // Meridian of phi meets the outer polygon's edge (i, i + 1) at the chord point
    // (1 - s) v_i + s v_{i+1}, s = sin(phi - phi_i) / (sin(phi - phi_i) + sin(phi_{i+1} - phi)),
    // whose weights are (1 - s, s): the same as the inside weights on that edge.
    const int n = t.rings.back().phi_count;
    const float step = kTwoPi / float(n);
    float local;
    const int i = outerEdge(t, phi, local);
    const float a = std::sin(local - float(i) * step);
    const float b = std::sin(float(i + 1) * step - local);
    // a, b >= 0 within the edge's azimuth range; clamp away rounding, and the sum is at least
    // sin(step) > 0 so the division is safe.
    const float s = std::clamp(a / std::max(a + b, 1e-6f), 0.0f, 1.0f);
    const int start = t.ring_start.back();
    return {{start + i, start + (i + 1) % n, t.outer_apex[size_t(i)]}, {1.0f - s, s, 0.0f}};
}

std::string formatNumber(float value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    return std::string(buffer, result.ptr);
}

template <typename T>
std::string joinList(const std::vector<DirectionRing>& rings, T (*get)(const DirectionRing&)) {
    std::string s;
    for (const DirectionRing& r : rings) {
        if (!s.empty()) s += ",";
        if constexpr (std::is_same_v<T, int>) {
            s += std::to_string(get(r));
        } else {
            s += formatNumber(get(r));
        }
    }
    return s;
}

float thetaOf(const DirectionRing& r) {
    return r.theta_degrees;
}
int phiCountOf(const DirectionRing& r) {
    return r.phi_count;
}
float offsetOf(const DirectionRing& r) {
    return r.phi_offset_degrees;
}

std::vector<DirectionRing> makeRings(const std::vector<float>& theta, const std::vector<int>& count,
                                     const std::vector<float>& offset = {}) {
    std::vector<DirectionRing> rings;
    for (size_t k = 0; k < theta.size(); ++k) {
        rings.push_back({theta[k], count[k], offset.empty() ? 0.0f : offset[k]});
    }
    return rings;
}

// Reads PREFIX n1,n2,... SUFFIX from the front of `text`, advancing it.
bool takeList(std::string_view& text, std::string_view prefix, std::string_view suffix,
              std::vector<float>& values) {
    if (text.substr(0, prefix.size()) != prefix) return false;
    text.remove_prefix(prefix.size());
    const size_t end = text.find(suffix);
    if (end == std::string_view::npos) return false;
    const std::string_view list = text.substr(0, end);
    const char* p = list.data();
    const char* const last = list.data() + list.size();
    while (p < last) {
        float v = 0.0f;
        const auto r = std::from_chars(p, last, v);
        if (r.ec != std::errc() || !std::isfinite(v)) return false;
        values.push_back(v);
        p = r.ptr;
        if (p < last && *p++ != ',') return false;
        if (p == last && list.back() == ',') return false;
    }
    text.remove_prefix(end + suffix.size());
    return !values.empty();
}

}  // namespace

glm::vec3 Direction::vector() const {
    return sphericalDirection(theta, phi);
}

DirectionSet::DirectionSet() : DirectionSet(thesis()) {}

DirectionSet::DirectionSet(std::string name, std::vector<DirectionRing> rings)
    : tables_(buildTables(std::move(name), std::move(rings))) {}

const DirectionSet& DirectionSet::thesis() {
    static const DirectionSet set("ecke2012-81",
                                  makeRings({0, 17, 34, 51, 68, 85}, {1, 6, 12, 18, 20, 24}));
    return set;
}

const DirectionSet& DirectionSet::ubo2003() {
    static const DirectionSet set("ubo2003-81",
                                  makeRings({0, 15, 30, 45, 60, 75}, {1, 6, 12, 18, 20, 24}));
    return set;
}

const DirectionSet& DirectionSet::ubo2014() {
    // Bonn's dome 1 (UBO2014): btflib's create_ubo_dome1_sampling gives these inclinations,
    // azimuth counts and azimuth offsets (README, "Directions").
    static const DirectionSet set(
        "ubo2014-151",
        makeRings({0, 11, 23.5f, 30, 37.5f, 45, 52.5f, 60, 67.5f, 75},
                  {1, 6, 12, 12, 12, 18, 18, 24, 24, 24}, {0, 15, 0, 15, 0, 0, 7.5f, 0, 7.5f, 0}));
    return set;
}

const std::vector<std::string>& DirectionSet::knownNames() {
    static const std::vector<std::string> names{"ecke2012-81", "ubo2003-81", "ubo2014-151"};
    return names;
}

DirectionSet DirectionSet::named(std::string_view name) {
    for (const DirectionSet* set : {&thesis(), &ubo2003(), &ubo2014()}) {
        if (set->name() == name) return *set;
    }
    std::string known;
    for (const std::string& n : knownNames()) known += (known.empty() ? "" : ", ") + n;
    throw Error("unknown direction set \"" + std::string(name) + "\" (known: " + known + ")");
}

DirectionSet DirectionSet::fromAttribute(std::string_view text) {
    // Readers ask for a package's set often (PackageInfo::directionSet): parse each text once.
    static std::mutex mutex;
    static std::map<std::string, DirectionSet, std::less<>> cache;
    {
        const std::lock_guard<std::mutex> lock(mutex);
        const auto it = cache.find(text);
        if (it != cache.end()) return it->second;
    }
    DirectionSet set = parseAttribute(text);
    const std::lock_guard<std::mutex> lock(mutex);
    if (cache.size() < 64) cache.emplace(std::string(text), set);
    return set;
}

DirectionSet DirectionSet::parseAttribute(std::string_view text) {
    const std::string quoted = "btf:directions \"" + std::string(text) + "\"";
    const size_t colon = text.find(": ");
    if (colon == std::string_view::npos || colon == 0)
        throw Error(quoted + " has no \"NAME: \" prefix");
    const std::string name(text.substr(0, colon));
    std::string_view rest = text.substr(colon + 2);
    std::vector<float> theta, offset;
    std::vector<float> count;
    if (!takeList(rest, "theta ", " deg with ", theta) || !takeList(rest, "", " phi steps", count))
        throw Error(quoted + " is not \"NAME: theta ... deg with ... phi steps, ...\"");
    if (rest.substr(0, 14) == ", phi offsets " && !takeList(rest, ", phi offsets ", " deg", offset))
        throw Error(quoted + ": unreadable phi offsets");
    if (rest.substr(0, 13) != ", theta-major" || count.size() != theta.size() ||
        (!offset.empty() && offset.size() != theta.size()))
        throw Error(quoted + ": the ring lists disagree");
    std::vector<int> counts;
    for (float c : count) {
        if (!(c >= 1.0f && c <= float(kMaxDirections) && c == std::floor(c)))
            throw Error(quoted + ": a phi count is not an integer in 1.." +
                        std::to_string(kMaxDirections));
        counts.push_back(int(c));
    }
    DirectionSet set(name, makeRings(theta, counts, offset));
    for (const std::string& known : knownNames()) {
        if (known == name && set != DirectionSet::named(known))
            throw Error(quoted + ": not the rings of the known set " + known);
    }
    return set;
}

std::string DirectionSet::attribute() const {
    const auto& r = rings();
    std::string s = name() + ": theta " + joinList(r, thetaOf) + " deg with " +
                    joinList(r, phiCountOf) + " phi steps";
    const bool offsets = std::any_of(r.begin(), r.end(), [](const DirectionRing& ring) {
        return ring.phi_offset_degrees != 0.0f;
    });
    if (offsets) s += ", phi offsets " + joinList(r, offsetOf) + " deg";
    return s + ", theta-major, phi ascending from " + (offsets ? "the ring's offset" : "0");
}

const std::string& DirectionSet::name() const {
    return tables_->name;
}
const std::vector<DirectionRing>& DirectionSet::rings() const {
    return tables_->rings;
}
int DirectionSet::ringCount() const {
    return int(tables_->rings.size());
}
int DirectionSet::ringStart(int ring) const {
    return ring >= ringCount() ? count() : tables_->ring_start[size_t(ring)];
}
int DirectionSet::count() const {
    return int(tables_->directions.size());
}
bool DirectionSet::isThesis() const {
    return *this == thesis();
}
bool DirectionSet::operator==(const DirectionSet& o) const {
    return tables_ == o.tables_ || tables_->rings == o.tables_->rings;
}
glsl::DirectionRings DirectionSet::shaderRings() const {
    return tables_->shader;
}

Direction DirectionSet::direction(int index) const {
    if (index < 0 || index >= count()) {
        throw Error("direction index " + std::to_string(index) + " out of range [0, " +
                    std::to_string(count()) + ")");
    }
    return tables_->directions[size_t(index)];
}

const std::vector<Direction>& DirectionSet::directions() const {
    return tables_->directions;
}

int DirectionSet::find(float theta_degrees, float phi_degrees, float tolerance_degrees) const {
    for (int k = 0; k < ringCount(); ++k) {
        const DirectionRing& r = rings()[size_t(k)];
        if (!(std::abs(theta_degrees - r.theta_degrees) <= tolerance_degrees)) continue;
        if (r.phi_count == 1) return ringStart(k);  // the pole matches any phi
        for (int j = 0; j < r.phi_count; ++j) {
            const float phi = r.phi_offset_degrees + 360.0f * float(j) / float(r.phi_count);
            float delta = std::fmod(phi_degrees - phi, 360.0f);
            if (delta < 0.0f) delta += 360.0f;
            if (std::min(delta, 360.0f - delta) <= tolerance_degrees) return ringStart(k) + j;
        }
    }
    return -1;
}

int DirectionSet::nearest(float theta, float phi) const {
    phi = wrapPhi(phi);
    return glsl::nearestOnRings(tables_->shader, sphericalDirection(clampTheta(theta), phi), phi);
}

int DirectionSet::nearest(const glm::vec3& w) const {
    // Scaling w does not change the argmax, so w need not be unit. Vertical or non-finite
    // w: any azimuth serves (the ring points then tie or compare false).
    return glsl::nearestDirection(tables_->shader, w);
}

DirectionTriple DirectionSet::nearestThree(float theta, float phi) const {
    const DirectionTables& t = *tables_;
    const int outer_ring = t.outerRing();
    theta = clampTheta(theta);
    phi = wrapPhi(phi);
    const glm::vec3 q = sphericalDirection(theta, phi);

    // Ring interval: theta_k <= theta < theta_{k+1}. Each ring's polygon lies at or inside its
    // theta (great arcs bow towards the pole) and above the ring inside it (checkRings), so
    // q lies in strip k or strip k + 1.
    int ring = 0;
    while (ring < outer_ring && theta >= t.ring_theta[size_t(ring + 1)]) ++ring;

    if (ring >= outer_ring - 1) {
        // Beyond the outer polygon (or on it, at a vertex): the horizon band.
        const int n = t.rings.back().phi_count;
        float local;
        const int i = outerEdge(t, phi, local);
        const glm::vec3& va = t.vectors[size_t(t.ring_start.back() + i)];
        const glm::vec3& vb = t.vectors[size_t(t.ring_start.back() + (i + 1) % n)];
        if (ring == outer_ring || glm::dot(q, glm::cross(va, vb)) < 0.0f) {
            return horizonTriple(t, phi);
        }
    }

    const int bin = std::min(int(phi * (float(kPhiBins) / kTwoPi)), kPhiBins - 1);
    int best = -1;
    float best_score = -3e38f;  // below triangleWeights' rejection score, so a bin's first
                                // candidate is always taken
    glm::vec3 best_weight(0.0f);
    const int last_strip = std::min(ring + 1, t.stripCount() - 1);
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
    const DirectionTriangle& tri = t.triangles[size_t(best)];
    return {tri.index, {best_weight.x, best_weight.y, best_weight.z}};
}

Image DirectionSet::buildIndexMap(int width, int height) const {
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

Direction direction(int index) {
    return DirectionSet::thesis().direction(index);
}
const std::vector<Direction>& directions() {
    return DirectionSet::thesis().directions();
}
int nearestDirection(float theta, float phi) {
    return DirectionSet::thesis().nearest(theta, phi);
}
int nearestDirection(const glm::vec3& w) {
    return DirectionSet::thesis().nearest(w);
}
DirectionTriple nearestThree(float theta, float phi) {
    return DirectionSet::thesis().nearestThree(theta, phi);
}
Image buildIndexMap(int width, int height) {
    return DirectionSet::thesis().buildIndexMap(width, height);
}

}  // namespace btf
