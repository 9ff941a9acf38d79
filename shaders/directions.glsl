// A direction set's rings and the nearest direction of the set to a query (thesis table
// 3.2a, 4.1.1), written once for the BTF shaders (btf_common.glsl, the set in the Btf block)
// and core/directions.h (through core/shared_glsl.h). The set is data: theta rings with a
// phi count and a phi offset each, indexed theta-major with phi ascending from the ring's
// offset; ring 0 is the single direction at the pole (README, "Directions").
#ifndef BTF_DIRECTIONS_GLSL
#define BTF_DIRECTIONS_GLSL

#include "prelude.glsl"
#include "shared_constants.glsl"

BTF_CONST float kDegree = 0.0174532925199433f;

// A set's rings as the shaders read them (std140: the C++ struct has the same layout, 16-byte
// members only). ring[k] = (theta in radians, phi count, phi offset in radians, index of the
// ring's first direction); shape = (ring count, direction count, 0, 0).
struct DirectionRings {
    vec4 ring[kMaxDirectionRings];
    ivec4 shape;
};

// Azimuth of w in [0, 2 pi), from +x towards +y.
BTF_INLINE float azimuth(vec3 w) {
    // atan(0, 0) is undefined in GLSL: a vertical direction's azimuth is arbitrary, take 0
    if (dot(vec2(w.x, w.y), vec2(w.x, w.y)) < 1e-24f) return 0.0f;
    float phi = atan(w.y, w.x);
    if (phi < 0.0f) phi += 2.0f * kPi;
    return phi >= 2.0f * kPi ? 0.0f : phi;
}

// Direction j of ring `ring`, in float: GLSL 4.50 has no double sin and cos, where
// core/directions.cpp's table (the index map's and direction()'s) rounds the double one.
BTF_INLINE vec3 ringDirection(DirectionRings set, int ring, int j) {
    vec4 r = set.ring[ring];
    float theta = r.x;
    float phi = r.z + 2.0f * kPi * float(j) / r.y;
    return vec3(sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta));
}

// Index of the direction with the largest dot product with w (any length), phi its azimuth
// in [0, 2 pi): on each ring the nearest point is the one nearest in azimuth (the dot product
// falls with |phi - phi_j| there), so one candidate per ring decides.
BTF_INLINE int nearestOnRings(DirectionRings set, vec3 w, float phi) {
    int best = 0;
    float best_dot = w.z;  // the pole
    for (int k = 1; k < set.shape.x; ++k) {
        vec4 r = set.ring[k];
        int n = int(r.y);
        int j = int(floor((phi - r.z) * (r.y / (2.0f * kPi)) + 0.5f));
        if (j < 0) j += n;  // an offset ring: phi just below its first point
        j = j % n;
        float d = dot(w, ringDirection(set, k, j));
        if (d > best_dot) {
            best_dot = d;
            best = int(r.w) + j;
        }
    }
    return best;
}

BTF_INLINE int nearestDirection(DirectionRings set, vec3 w) {
    return nearestOnRings(set, w, azimuth(w));
}

#endif  // BTF_DIRECTIONS_GLSL
