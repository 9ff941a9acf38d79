// CPU reference of the GL relief shader: relaxed cone stepping and binary search (thesis
// section 3.1.2, fig. 3.3; Policarpo & Oliveira 2008, "Relaxed Cone Stepping for Relief
// Mapping", GPU Gems 3 ch. 18), and a dense linear search to check it against.
#include "core/relief_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace btf {
namespace {

// A ray in height units: position p0 + t * d with p.z in height units ([0, 1]), (u, v) as
// given. `t_end` is where it leaves the volume (bottom, or the side of a non-tiled square).
struct HeightRay {
    glm::vec3 p0, d;
    float t_bottom, t_end;
};

std::optional<HeightRay> heightRay(const ReliefMap& map, const glm::vec3& entry,
                                   const glm::vec3& direction) {
    if (!(direction.z < 0.0f)) return std::nullopt;  // rays must descend to meet the surface
    for (int axis = 0; axis < 3; ++axis)
        if (!std::isfinite(entry[axis]) || !std::isfinite(direction[axis])) return std::nullopt;
    HeightRay r;
    r.p0 = glm::vec3(entry.x, entry.y, entry.z / map.depth);  // depth > 0 (buildReliefMap)
    r.d = glm::vec3(direction.x, direction.y, direction.z / map.depth);
    r.t_bottom = std::max(0.0f, r.p0.z / -r.d.z);  // -d.z > 0
    // A ray that all but stays level (or a denormal direction) would take steps and a path
    // too long for floats: treat it as level, a miss.
    const float length = glm::length(direction);
    if (!std::isfinite(r.t_bottom) || -direction.z < 1e-12f * length) return std::nullopt;
    r.t_end = r.t_bottom;
    if (!map.tiled) {
        for (int axis = 0; axis < 2; ++axis) {
            const float p = r.p0[axis];
            const float d = r.d[axis];
            if (!(p >= 0.0f && p <= 1.0f)) return std::nullopt;  // entry outside the square
            if (d > 0.0f) r.t_end = std::min(r.t_end, (1.0f - p) / d);
            if (d < 0.0f) r.t_end = std::min(r.t_end, -p / d);
        }
    }
    return r;
}

// Height of the ray above the surface at t (<= 0: at or below it).
float gapAt(const ReliefMap& map, const HeightRay& r, float t) {
    const glm::vec3 p = r.p0 + t * r.d;
    const float z = t >= r.t_bottom ? 0.0f : p.z;  // land exactly on the floor, not 1 ulp above
    return z - map.heightAt(p.x, p.y);
}

ReliefHit bisect(const ReliefMap& map, const HeightRay& r, const glm::vec3& entry,
                 const glm::vec3& direction, float lo, float hi, int binary_steps, int steps) {
    for (int n = 0; n < binary_steps; ++n) {
        const float mid = 0.5f * (lo + hi);
        (gapAt(map, r, mid) <= 0.0f ? hi : lo) = mid;
    }
    ReliefHit hit;
    hit.t = 0.5f * (lo + hi);
    hit.position = entry + hit.t * direction;
    hit.steps = steps;
    return hit;
}

}  // namespace

std::optional<ReliefHit> traceRelief(const ReliefMap& map, const glm::vec3& entry,
                                     const glm::vec3& direction, int cone_steps, int binary_steps) {
    const std::optional<HeightRay> ray = heightRay(map, entry, direction);
    if (!ray) return std::nullopt;
    const HeightRay& r = *ray;
    const float run = std::sqrt(r.d.x * r.d.x + r.d.y * r.d.y);  // horizontal speed
    // Unit horizontal direction; a vertical ray (run 0) has none and needs none: it meets the
    // surface exactly once, whatever the cone.
    const glm::vec2 horizontal = run > 0.0f ? glm::vec2(r.d.x, r.d.y) / run : glm::vec2(0.0f);
    const float fall = -r.d.z;  // > 0: height lost per t
    // Cone steps shrink geometrically where the ray closes in on a surface that falls away
    // under it (the cone's apex is on the surface below the ray), and would crawl towards the
    // hit without crossing it. A floor on the step lets the ray cross: at least kMinStepSamples
    // of a sample spacing horizontally or kMinStepHeight in height, whichever is the shorter
    // step. Only a feature thinner than that can be stepped over, as by a linear search at
    // that resolution.
    const float spacing = std::min(map.spacingU(), map.spacingV());
    const float min_dt = std::min(
        run > 0.0f ? kMinStepSamples * spacing / run : std::numeric_limits<float>::infinity(),
        kMinStepHeight / fall);
    float t_prev = 0.0f;
    float t = 0.0f;
    for (int n = 0;; ++n) {
        const glm::vec3 p = r.p0 + t * r.d;
        const float gap = gapAt(map, r, t);
        if (gap <= 0.0f) {
            if (n == 0) return bisect(map, r, entry, direction, 0.0f, 0.0f, 0, 0);
            return bisect(map, r, entry, direction, t_prev, t, binary_steps, n);
        }
        if (n == cone_steps || t >= r.t_end) return std::nullopt;
        // Thesis fig. 3.3: go to where the ray leaves the relaxed cone standing on the surface
        // below p: run * dt = c * (gap - fall * dt). c > 0 and fall > 0, so the divisor is > 0.
        const float c = map.coneRatioAlong(p.x, p.y, horizontal);
        const float dt = std::max(c * gap / (run + c * fall), min_dt);
        t_prev = t;
        t = std::min(t + dt, r.t_end);
    }
}

std::optional<ReliefHit> traceLinear(const ReliefMap& map, const glm::vec3& entry,
                                     const glm::vec3& direction, int linear_steps,
                                     int binary_steps) {
    const std::optional<HeightRay> ray = heightRay(map, entry, direction);
    if (!ray || linear_steps < 1) return std::nullopt;
    const HeightRay& r = *ray;
    if (gapAt(map, r, 0.0f) <= 0.0f) return bisect(map, r, entry, direction, 0.0f, 0.0f, 0, 0);
    float t_prev = 0.0f;
    for (int n = 1; n <= linear_steps; ++n) {
        const float t = n == linear_steps ? r.t_end : r.t_end * float(n) / float(linear_steps);
        if (gapAt(map, r, t) <= 0.0f)
            return bisect(map, r, entry, direction, t_prev, t, binary_steps, n);
        t_prev = t;
    }
    return std::nullopt;
}

}  // namespace btf
