// The environment light as the shaders see it (runtime/environment.h, core/environment.h):
// the sky folded onto the 81 light directions of the set. Mirrors runtime/environment.h's
// EnvironmentUniforms (std140).
#ifndef BTF_ENVIRONMENT_BLOCK_GLSL
#define BTF_ENVIRONMENT_BLOCK_GLSL

#include "shared_constants.glsl"

layout(std140, binding = kEnvironmentBlockBinding) uniform EnvironmentLight {
    // xyz: E_i, the sky's radiance integrated against direction i's hat function
    // (core/environment.h directionIrradiance), radiance x steradians
    vec4 env_irradiance[kDirectionCount];
    vec4 env_direction[kDirectionCount];  // xyz: direction i of the set, unit, tangent space
    // xyz: sum_i E_i / E0, the share of the BTF's ambient the fold counts (btf_environment.glsl);
    // w: 1 when the directional light is on, else 0
    vec4 env_total;
    // x: 1 / E0 of the package (the BTF holds Ta + E0 x reflectance)
    vec4 env_scale;
};

#endif  // BTF_ENVIRONMENT_BLOCK_GLSL
