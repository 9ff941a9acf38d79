// The BTF under the environment (runtime/environment.h): the decompression of btf_common.glsl
// with the light already summed, reading the fold of env_fold.comp. Per pixel it costs what
// the lights cost nowhere: one pass over the levels' weights, as for a single light, with
// three folded texels (R, G, B) per weight group instead of one eigen texel. Every
// interpolation mode keeps its view interpolation (nearest: the nearest view; mean and fit:
// the folded mean over the three nearest views; full: the three views, each with its
// projection); the lights are interpolated by the fold itself, with the same hat functions.
#ifndef BTF_BTF_ENVIRONMENT_GLSL
#define BTF_BTF_ENVIRONMENT_GLSL

#include "btf_common.glsl"
#include "environment_block.glsl"

layout(binding = TEX_FOLDED) uniform sampler2D folded_map;
layout(binding = TEX_FOLDED_MEAN) uniform sampler2D folded_mean_map;

// levelSum with the light folded: RGB.
vec3 foldedLevelSum(int view, vec2 pixel, int first, float first_weight) {
    bool periodic = periodicImage(view);
    vec3 rgb = vec3(0.0f);
    for (int k = first; k < btf_shape.x; ++k) {
        float level_weight = k == first ? first_weight : 1.0f;
        vec3 level = vec3(0.0f);
        for (int c = 0; c < 3; ++c) {
            int used = min(group_count[c], (components[c] + 3) / 4);
            for (int n = 0; n < used; ++n) {
                int g = first_group[c] + n;
                vec4 lanes = vec4(lessThan(ivec4(0, 1, 2, 3) + 4 * n, ivec4(components[c])));
                vec4 w = levelWeights(k, g, pixel, periodic) * lanes;
                int y = btf_directions.shape.y * g + view;
                level.x += dot(w, texelFetch(folded_map, ivec2(3 * k, y), 0));
                level.y += dot(w, texelFetch(folded_map, ivec2(3 * k + 1, y), 0));
                level.z += dot(w, texelFetch(folded_map, ivec2(3 * k + 2, y), 0));
            }
        }
        rgb += level_weight * level;
    }
    return rgb;
}

// Row 0: the folded mean ABRDF, row 1: the folded fitted mean, of view `view`.
vec3 foldedMean(int view, int row) {
    return texelFetch(folded_mean_map, ivec2(view, row), 0).xyz;
}

// sum_i (E_i / E0) BTF(p, v, l_i) at level of detail lod (btfRadiance's levels): RGB.
vec3 btfEnvironmentRadiance(vec3 p, vec3 v, float lod) {
    lod = clamp(lod, 0.0f, float(btf_shape.x));
    int first = int(floor(lod));
    float first_weight = 1.0f - (lod - float(first));
    vec3 rgb = vec3(0.0f);
#if defined(INTERP_FULL) || defined(INTERP_MEAN) || defined(INTERP_FIT)
    ivec3 views;
    vec3 view_weights;
    nearestThree(v, views, view_weights);
#endif
#if defined(INTERP_FULL)
    for (int i = 0; i < 3; ++i) {
        if (view_weights[i] <= 0.0f) continue;
        vec2 pixel = imagePixel(imagePoint(views[i], p));
        rgb += view_weights[i] *
               (foldedMean(views[i], 0) + foldedLevelSum(views[i], pixel, first, first_weight));
    }
#else
    int view = nearestDirection(btf_directions, v);
#if defined(INTERP_MEAN) || defined(INTERP_FIT)
    int row = 0;
#if defined(INTERP_FIT)
    row = 1;
#endif
    for (int i = 0; i < 3; ++i) rgb += view_weights[i] * foldedMean(views[i], row);
#else
    rgb = foldedMean(view, 0);
#endif
    rgb += foldedLevelSum(view, imagePixel(imagePoint(view, p)), first, first_weight);
#endif
    return rgb;
}

// The BTF's radiance at entry p under the environment and, when on, the directional light.
// The BTF holds Ta + E0 x reflectance: the fold counts the ambient sum_i E_i / E0 times,
// so that share is taken out again, with Ta read at the entry (exact for a constant Ta).
vec3 btfLitRadiance(vec3 p, vec3 v, vec3 l, float lod) {
    vec2 uv = isTiled() ? p.xy : clamp(p.xy, 0.0f, 1.0f);
    vec3 ta = max(sampleGrid(ambient_map, uv).xyz, vec3(0.0f));
    vec3 base = env_total.w != 0.0f ? btfRadiance(p, v, l, lod) : ta;
    return base + btfEnvironmentRadiance(p, v, lod) - env_total.xyz * ta;
}

#endif  // BTF_BTF_ENVIRONMENT_GLSL
