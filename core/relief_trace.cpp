// CPU reference of the GL relief shader: relaxed cone stepping and binary search (thesis
// section 3.1.2, fig. 3.3; Policarpo & Oliveira 2008, "Relaxed Cone Stepping for Relief
// Mapping", GPU Gems 3 ch. 18), and a dense linear search to check it against. Which rays
// are stepped, the minimum step and the step itself are the shader's (relief_step.glsl).
#include "core/relief_map.h"
#include "core/shared_glsl.h"

#include <algorithm>
#include <cmath>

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
    if (!glsl::steppableRay(entry, direction)) return std::nullopt;
    HeightRay r;
    r.p0 = glm::vec3(entry.x, entry.y, entry.z / map.depth);  // depth > 0 (buildReliefMap)
    r.d = glm::vec3(direction.x, direction.y, direction.z / map.depth);
    r.t_bottom = std::max(0.0f, r.p0.z / -r.d.z);  // -d.z > 0
    if (!std::isfinite(r.t_bottom)) return std::nullopt;
    r.t_end = r.t_bottom;
    if (!map.tiled) {
        // Entry outside the square: a miss here, where the shader's callers clamp the entry
        // instead (their box entry can round a hair outside the patch).
        for (int axis = 0; axis < 2; ++axis)
            if (!(r.p0[axis] >= 0.0f && r.p0[axis] <= 1.0f)) return std::nullopt;
        r.t_end = glsl::squareExit(r.p0, r.d, 1.0f, r.t_end);
    }
    return r;
}

// Height of the ray above the surface at t (<= 0: at or below it).
float gapAt(const ReliefMap& map, const HeightRay& r, float t) {
    const glm::vec3 p = r.p0 + t * r.d;
    return glsl::rayHeight(t, r.t_bottom, p.z) - map.heightAt(p.x, p.y);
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
    const float min_dt = glsl::minConeStep(run, fall, std::min(map.spacingU(), map.spacingV()));
    float t_prev = 0.0f;
    float t = 0.0f;
    for (int n = 0;; ++n) {
        const glm::vec3 p = r.p0 + t * r.d;
        const float gap = gapAt(map, r, t);
        if (gap <= 0.0f) {
            if (n == 0) return bisect(map, r, entry, direction, 0.0f, 0.0f, 0, 0);
            return bisect(map, r, entry, direction, t_prev, t, binary_steps, n);
        }
        if (n >= cone_steps || t >= r.t_end) return std::nullopt;
        const float c = map.coneRatioAlong(p.x, p.y, horizontal);
        const float dt = glsl::coneStep(c, gap, run, fall, min_dt);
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
