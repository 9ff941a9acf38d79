// The direction set's rings and the nearest direction of the set to a query (thesis table
// 3.2a, 4.1.1), written once for the BTF shaders (btf_common.glsl) and core/directions.h
// (through core/shared_glsl.h): theta 0, 17, ..., 85 degrees with 1, 6, 12, 18, 20, 24 phi
// steps, indexed theta-major with phi ascending from 0.
#ifndef BTF_DIRECTIONS_GLSL
#define BTF_DIRECTIONS_GLSL

#include "prelude.glsl"
#include "shared_constants.glsl"

BTF_CONST int kRingCount = 6;
BTF_CONST float kRingThetaStepDegrees = 17.0f;  // ring k at theta = 17 k degrees
BTF_CONST float kDegree = 0.0174532925199433f;

// Directions on ring `ring`, equally spaced in phi.
BTF_CONST_FN int ringPhiCount(int ring) {
    return ring == 0 ? 1 : ring == 1 ? 6 : ring == 2 ? 12 : ring == 3 ? 18 : ring == 4 ? 20 : 24;
}

// Index of the first direction of ring `ring`.
BTF_CONST_FN int ringStart(int ring) {
    int start = 0;
    for (int k = 0; k < ring; ++k) start += ringPhiCount(k);
    return start;
}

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
BTF_INLINE vec3 ringDirection(int ring, int j) {
    float theta = kRingThetaStepDegrees * float(ring) * kDegree;
    float phi = 2.0f * kPi * float(j) / float(ringPhiCount(ring));
    return vec3(sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta));
}

// Index of the direction with the largest dot product with w (any length), phi its azimuth
// in [0, 2 pi): on each ring the nearest point is the one nearest in azimuth (the dot product
// falls with |phi - phi_j| there), so 6 candidates decide.
BTF_INLINE int nearestOnRings(vec3 w, float phi) {
    int best = 0;
    float best_dot = w.z;  // the pole
    for (int k = 1; k < kRingCount; ++k) {
        int n = ringPhiCount(k);
        int j = int(floor(phi * (float(n) / (2.0f * kPi)) + 0.5f)) % n;
        float d = dot(w, ringDirection(k, j));
        if (d > best_dot) {
            best_dot = d;
            best = ringStart(k) + j;
        }
    }
    return best;
}

BTF_INLINE int nearestDirection(vec3 w) {
    return nearestOnRings(w, azimuth(w));
}

#endif  // BTF_DIRECTIONS_GLSL
