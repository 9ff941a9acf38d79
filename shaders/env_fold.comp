// The BTF folded with the environment (runtime/environment.h): the BTF is linear in the
// light, so sum_i (E_i / E0) BTF(x, v, l_i) = M(v) + sum_kj d_kj(x) F_kj(v) with the PCA's
// weights d (thesis eq. 3.10) untouched and, per view v, level k and component j,
//     F_kj(v) = sum_i (E_i / E0) e_kj(v, l_i)     (thesis eq. 3.11's eigen-ABRDFs)
// per RGB channel of E (the components live in YCbCr, the sky in RGB: component j of channel
// c adds e ycbcrToRgb(unit c) to RGB, so each RGB channel of the fold carries that column's
// entry). M(v) folds the mean ABRDF (row 0) and the fitted mean (row 1) the same way.
// FOLD_LEVELS: one invocation per folded texel (3 k + rgb, 81 g + view) of the levels map.
// FOLD_MEAN: one per (view, row) of the mean map.
#include "environment_block.glsl"
#include "mean_fit.glsl"
#include "shared_constants.glsl"
#include "ycbcr.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = TEX_EIGEN) uniform sampler2D eigen_map;
layout(binding = TEX_MEAN) uniform sampler2D mean_map;
layout(binding = TEX_MEAN_FIT) uniform sampler2D mean_fit_map;
layout(rgba32f, binding = 0) uniform writeonly image2D folded;

// x levels L, y groups G, z first group of Cb, w first group of Cr
uniform ivec4 fold_shape;
// x: 1 when the package has a fitted mean
uniform ivec4 fold_flags;

void main() {
    ivec2 id = ivec2(gl_GlobalInvocationID.xy);
#if defined(FOLD_LEVELS)
    if (id.x >= 3 * fold_shape.x || id.y >= kDirectionCount * fold_shape.y) return;
    int k = id.x / 3, rgb = id.x % 3;
    int g = id.y / kDirectionCount, view = id.y % kDirectionCount;
    int channel = g < fold_shape.z ? 0 : (g < fold_shape.w ? 1 : 2);
    vec3 unit =
        vec3(channel == 0 ? 1.0f : 0.0f, channel == 1 ? 1.0f : 0.0f, channel == 2 ? 1.0f : 0.0f);
    float column = ycbcrToRgb(unit)[rgb];
    vec4 sum = vec4(0.0f);
    for (int i = 0; i < kDirectionCount; ++i)
        sum += env_irradiance[i][rgb] *
               texelFetch(eigen_map, ivec2(kDirectionCount * k + i, kDirectionCount * g + view), 0);
    imageStore(folded, id, sum * (column * env_scale.x));
#else
    if (id.x >= kDirectionCount || id.y >= 2) return;
    int view = id.x;
    vec3 sum = vec3(0.0f);
    if (id.y == 0) {
        for (int i = 0; i < kDirectionCount; ++i)
            sum += env_irradiance[i].xyz * ycbcrToRgb(texelFetch(mean_map, ivec2(i, view), 0).xyz);
    } else if (fold_flags.x != 0) {
        vec3 ka = texelFetch(mean_fit_map, ivec2(0, 0), 0).xyz;
        vec3 kd = texelFetch(mean_fit_map, ivec2(1, 0), 0).xyz;
        vec3 ks = texelFetch(mean_fit_map, ivec2(2, 0), 0).xyz;
        float s = texelFetch(mean_fit_map, ivec2(3, 0), 0).x;
        vec3 v = env_direction[view].xyz;
        for (int i = 0; i < kDirectionCount; ++i)
            sum +=
                env_irradiance[i].xyz * ycbcrToRgb(meanFit(ka, kd, ks, s, env_direction[i].xyz, v));
    }
    imageStore(folded, id, vec4(sum * env_scale.x, 0.0f));
#endif
}
