// The GLSL/C++ bridge: lets a shader file compile both as GLSL 4.50 core and as C++17 with
// GLM, so the lighting models exist once (README, "Code the GPU and the CPU share"). In the manner
// of nvpro-samples' nvvkhl/shaders/func.h and Falcor's HostDeviceShared.slangh.
//
// C++ use: include <glm/glm.hpp> first, then include the .glsl file inside a namespace
// (core/lighting.h uses btf::glsl). This file includes no headers itself, because it is
// expanded inside that namespace.
//
// Writing code that both languages accept:
// - float literals carry the f suffix (1.0f): in C++ 1.0 is a double, and GLM's templates
//   refuse mixed float/double arguments (max(0.0, x) does not compile for a float x);
// - no implicit int/float mixing: write 2.0f * x, float(i);
// - no swizzles beyond single components: GLM_FORCE_XYZW_ONLY leaves only .x .y .z .w, so
//   write vec3(td) for td.rgb and td.w for td.a;
// - no arrays, structs with constructors, or `out` keywords: use OUT(T) / INOUT(T);
// - functions are declared BTF_INLINE (a header included by many C++ files needs inline),
//   constants BTF_CONST (constexpr in C++, so that static_asserts can compare them), and
//   integer functions that C++ tables are built from BTF_CONST_FN (constexpr in C++);
// - pow(x, y) is undefined in GLSL for x < 0, and for x = 0 with y <= 0: guard its base.
//
// A light's quantities (shaders/lighting_light.glsl) have the types lfloat, lvec3 and lbool:
// float, vec3 and bool here, lanes of several lights in core/lighting_lanes.h. Code in them
// has no branches and chooses with pick(condition, a, b); || and && combine lbools.
#ifndef BTF_PRELUDE_GLSL
#define BTF_PRELUDE_GLSL

#ifdef __cplusplus

using glm::ivec2;
using glm::ivec3;
using glm::ivec4;
using glm::mat3;
using glm::mat4;
using glm::vec2;
using glm::vec3;
using glm::vec4;

using glm::abs;
using glm::atan;
using glm::clamp;
using glm::cos;
using glm::cross;
using glm::dot;
using glm::exp;
using glm::exp2;
using glm::floor;
using glm::fract;
using glm::inversesqrt;
using glm::isinf;
using glm::isnan;
using glm::length;
using glm::log;
using glm::log2;
using glm::max;
using glm::min;
using glm::mix;
using glm::normalize;
using glm::pow;
using glm::reflect;
using glm::sin;
using glm::sqrt;

using lfloat = float;
using lvec3 = glm::vec3;
using lbool = bool;

#define OUT(T) T&
#define INOUT(T) T&
#define BTF_INLINE inline
#define BTF_CONST constexpr
#define BTF_CONST_FN constexpr

#else  // GLSL

#define lfloat float
#define lvec3 vec3
#define lbool bool

#define OUT(T) out T
#define INOUT(T) inout T
#define BTF_INLINE
#define BTF_CONST const
#define BTF_CONST_FN

#endif

const float kPi = 3.14159265358979f;
const float kInvPi = 0.318309886183791f;

// condition ? a : b, as lanes of several lights write it (core/lighting_lanes.h).
BTF_INLINE float pick(bool condition, float a, float b) {
    return condition ? a : b;
}

BTF_INLINE vec3 pick(bool condition, vec3 a, vec3 b) {
    return condition ? a : b;
}

// Neither NaN nor infinite (GLSL has no isfinite).
BTF_INLINE bool isFiniteValue(float x) {
    return !isnan(x) && !isinf(x);
}

#endif  // BTF_PRELUDE_GLSL
