// The rules of relaxed cone stepping (thesis section 3.1.2, fig. 3.3; Policarpo & Oliveira
// 2008, "Relaxed Cone Stepping for Relief Mapping", GPU Gems 3 ch. 18) that the relief
// shader's traceRelief (relief_common.glsl) and its CPU reference (core/relief_trace.cpp,
// through core/shared_glsl.h) share: which rays are stepped, the floor on a step, the step.
// Units as in core/relief_map.h: t along the ray in height units, (u, v) texture space.
#ifndef BTF_RELIEF_STEP_GLSL
#define BTF_RELIEF_STEP_GLSL

#include "prelude.glsl"

// Smallest relaxed cone step: the shorter of kMinStepSamples sample spacings horizontally
// and kMinStepHeight height units vertically (core/relief_map.h takes them from here).
BTF_CONST float kMinStepSamples = 1.0f / 64.0f;
BTF_CONST float kMinStepHeight = 1.0f / 4096.0f;
BTF_CONST float kHuge = 1e30f;  // "no limit", finite in GLSL

// Whether a ray from `entry` along `direction` (volume units, any length) can meet the
// height field from above: it must be finite and descend by at least 1e-12 of its length
// (an all but level ray would take steps and a path too long for floats).
BTF_INLINE bool steppableRay(vec3 entry, vec3 direction) {
    if (!(direction.z < 0.0f)) return false;
    for (int axis = 0; axis < 3; ++axis) {
        if (!isFiniteValue(entry[axis]) || !isFiniteValue(direction[axis])) return false;
    }
    return !(-direction.z < 1e-12f * length(direction));
}

// The floor on a cone step, in t: cone steps shrink geometrically where the ray closes in on
// a surface that falls away under it and would crawl towards the hit without crossing it.
// run and fall: the ray's horizontal speed ((u, v) units) and its height lost (height units)
// per unit t, fall > 0; spacing: the smaller sample spacing. Only a feature thinner than
// this step can be stepped over, as by a linear search at that resolution.
BTF_INLINE float minConeStep(float run, float fall, float spacing) {
    return min(run > 0.0f ? kMinStepSamples * spacing / run : kHuge, kMinStepHeight / fall);
}

// Thesis fig. 3.3: the step to where the ray leaves the relaxed cone of ratio `cone` standing
// on the surface `gap` height units below it, run dt = cone (gap - fall dt); cone > 0 and
// fall > 0, so the divisor is > 0. At least min_dt.
BTF_INLINE float coneStep(float cone, float gap, float run, float fall, float min_dt) {
    return max(cone * gap / (run + cone * fall), min_dt);
}

// The smaller of t and where p + t d leaves the square [0, side]^2 in (u, v): the patch's
// side walls bound a ray's path (p inside the square).
BTF_INLINE float squareExit(vec3 p, vec3 d, float side, float t) {
    for (int axis = 0; axis < 2; ++axis) {
        if (d[axis] > 0.0f) t = min(t, (side - p[axis]) / d[axis]);
        if (d[axis] < 0.0f) t = min(t, -p[axis] / d[axis]);
    }
    return t;
}

// The ray's height (height units) at t for a ray that reaches the bottom at t_bottom: exactly
// the floor from there on, not 1 ulp above.
BTF_INLINE float rayHeight(float t, float t_bottom, float z) {
    return t >= t_bottom ? 0.0f : z;
}

#endif  // BTF_RELIEF_STEP_GLSL
