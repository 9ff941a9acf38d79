// The light-dependent parts of shaders/lighting.glsl (shaders/lighting_light.glsl) for
// kLightLanes lights at once: btf::glsl::lanes::cookTorranceLight(view, n, l, v) and the
// others, with l an lvec3 of kLightLanes directions and the result an lvec3 of their
// reflectances. Lane k gives what btf::glsl's one-light function gives for light k, bit for
// bit (tests/core/lighting_lanes_test.cpp): each lane operation is the IEEE operation the
// scalar code performs (+ - * / and sqrt are exactly rounded; min, max and clamp as GLM
// defines them), exp and pow call the scalar functions lane by lane, and no operation is
// fused (the project builds for baseline x86-64, which has no fused multiply-add; a build
// for a CPU with one would have to keep the compiler from contracting either side).
//
// The lanes are GCC/Clang vector extensions of 4 floats: SSE2 on x86-64, which every such
// CPU has, so the code needs no dispatch by instruction set.
#pragma once

#include "core/lighting.h"

#include <glm/glm.hpp>

#include <cmath>
#include <cstdint>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace btf::glsl::lanes {

constexpr int kLightLanes = 4;  // the initializers below list 4

// kLightLanes floats.
struct lfloat {
    typedef float Vector __attribute__((vector_size(sizeof(float) * kLightLanes)));
    Vector v;

    lfloat() = default;
    // Implicit: the shared code's constants and the view's scalars. (Not Vector{} + s, which
    // turns -0 into +0.)
    lfloat(float s) : v(Vector{s, s, s, s}) {}
    explicit lfloat(Vector x) : v(x) {}
    float operator[](int k) const { return v[k]; }
};

// kLightLanes conditions (lanes of all ones or zeros, as the vector comparisons give them).
struct lbool {
    typedef int32_t Mask __attribute__((vector_size(sizeof(int32_t) * kLightLanes)));
    Mask m;

    lbool() = default;
    lbool(bool b) : m(Mask{} - int32_t(b)) {}  // implicit: a condition of the view, all lanes
    explicit lbool(Mask x) : m(x) {}
    bool operator[](int k) const { return m[k] != 0; }
};

inline lfloat operator+(lfloat a, lfloat b) {
    return lfloat(a.v + b.v);
}
inline lfloat operator-(lfloat a, lfloat b) {
    return lfloat(a.v - b.v);
}
inline lfloat operator*(lfloat a, lfloat b) {
    return lfloat(a.v * b.v);
}
inline lfloat operator/(lfloat a, lfloat b) {
    return lfloat(a.v / b.v);
}
inline lfloat operator-(lfloat a) {
    return lfloat(-a.v);
}

inline lbool operator<(lfloat a, lfloat b) {
    return lbool(a.v < b.v);
}
inline lbool operator<=(lfloat a, lfloat b) {
    return lbool(a.v <= b.v);
}
inline lbool operator>(lfloat a, lfloat b) {
    return lbool(a.v > b.v);
}
inline lbool operator>=(lfloat a, lfloat b) {
    return lbool(a.v >= b.v);
}
// Lane by lane, both sides evaluated (GLSL's scalar || and && short-circuit; the shared code
// only combines conditions that are defined either way).
inline lbool operator||(lbool a, lbool b) {
    return lbool(a.m | b.m);
}
inline lbool operator&&(lbool a, lbool b) {
    return lbool(a.m & b.m);
}

inline lfloat pick(lbool c, lfloat a, lfloat b) {
    return lfloat(c.m ? a.v : b.v);
}

// GLM's definitions, lane by lane: min(x, y) = y < x ? y : x, max(x, y) = x < y ? y : x,
// clamp(x, lo, hi) = min(max(x, lo), hi) (they differ from minps/maxps at signed zeros).
inline lfloat min(lfloat x, lfloat y) {
    return pick(y < x, y, x);
}
inline lfloat max(lfloat x, lfloat y) {
    return pick(x < y, y, x);
}
inline lfloat clamp(lfloat x, lfloat lo, lfloat hi) {
    return min(max(x, lo), hi);
}
using glm::clamp;  // the scalar forms, which name lookup would otherwise hide here
using glm::max;
using glm::min;

inline lfloat sqrt(lfloat x) {
#if defined(__SSE__)
    return lfloat(_mm_sqrt_ps(x.v));
#else
    lfloat r;
    for (int k = 0; k < kLightLanes; ++k) r.v[k] = std::sqrt(x.v[k]);
    return r;
#endif
}
inline lfloat exp(lfloat x) {
    lfloat r;
    for (int k = 0; k < kLightLanes; ++k) r.v[k] = std::exp(x.v[k]);
    return r;
}
inline lfloat pow(lfloat x, float y) {
    lfloat r;
    for (int k = 0; k < kLightLanes; ++k) r.v[k] = std::pow(x.v[k], y);
    return r;
}

// kLightLanes 3-vectors, one lfloat per component.
struct lvec3 {
    lfloat x, y, z;

    lvec3() = default;
    explicit lvec3(float s) : x(s), y(s), z(s) {}
    lvec3(const glm::vec3& a) : x(a.x), y(a.y), z(a.z) {}  // the same vector in every lane
    lvec3(lfloat a, lfloat b, lfloat c) : x(a), y(b), z(c) {}
    glm::vec3 operator[](int k) const { return {x[k], y[k], z[k]}; }
};

inline lvec3 operator+(const lvec3& a, const lvec3& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline lvec3 operator-(const lvec3& a, const lvec3& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline lvec3 operator*(const lvec3& a, lfloat s) {
    return {a.x * s, a.y * s, a.z * s};
}
inline lvec3 operator/(const lvec3& a, lfloat s) {
    return {a.x / s, a.y / s, a.z / s};
}

// GLM's dot of 3-vectors: (a.x b.x + a.y b.y) + a.z b.z.
inline lfloat dot(const lvec3& a, const lvec3& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline lvec3 cross(const lvec3& a, const lvec3& b) {
    return {a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y};
}

inline lvec3 pick(lbool c, const lvec3& a, const lvec3& b) {
    return {pick(c, a.x, b.x), pick(c, a.y, b.y), pick(c, a.z, b.z)};
}

#include "shaders/lighting_light.glsl"

}  // namespace btf::glsl::lanes
