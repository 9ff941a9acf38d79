// BTF decompression (thesis 4.1, algorithms 3 and 4): direction indices, the rectifying
// projection per view, mean + weighted eigen-ABRDFs per pyramid level, YCbCr -> RGB.
//
// Package layout: core/package.h (eigen texel (n k + light, n g + view), n the direction
// set's count, btf_directions.shape.y; weight tile (k, g) at level_tile[k].xy + (g s_k, 0), pixel (px, py) of
// level k at tile + (px, py), py = 0 the image's top row; mean texel (light, view);
// projection texels (0, view) = (sx, sy, tx), (1, view) = (ty, ox, oy); index maps over phi
// (x) and theta (y, row 0 = theta 0)).
// Uploaded as is (runtime/textures.h), read with texelFetch.
#ifndef BTF_BTF_COMMON_GLSL
#define BTF_BTF_COMMON_GLSL

#include "directions.glsl"
#include "mean_fit.glsl"
#include "projection.glsl"
#include "relief_common.glsl"
#include "shared_constants.glsl"
#include "ycbcr.glsl"

// Mirrors runtime/btf_renderer.h's BtfUniforms (std140).
layout(std140, binding = kBtfBlockBinding) uniform Btf {
    ivec4 btf_shape;                  // x levels L, y groups G, z resolution R
    ivec4 first_group;                // xyz: first texel group of Y, Cb, Cr
    ivec4 group_count;                // xyz: groups of Y, Cb, Cr
    ivec4 level_tile[kMaxBtfLevels];  // xy origin of the level's group-0 weight tile, z size s_k
    DirectionRings btf_directions;    // the package's direction set
};

layout(binding = TEX_EIGEN) uniform sampler2D eigen_map;
layout(binding = TEX_WEIGHT) uniform sampler2D weight_map;
layout(binding = TEX_MEAN) uniform sampler2D mean_map;
layout(binding = TEX_MEAN_FIT) uniform sampler2D mean_fit_map;
layout(binding = TEX_INDEX) uniform sampler2D index_map;
layout(binding = TEX_INDEX_WEIGHT) uniform sampler2D index_weight_map;
layout(binding = TEX_PROJECTION) uniform sampler2D projection_map;

// ---------------------------------------------------------------------------------------
// Directions: directions.glsl (core/directions.h), and the index maps.

// Thesis fig. 4.3: the three nearest directions and their barycentric weights, from the
// index maps' texel holding (theta, phi) (theta clamped to the horizon).
void nearestThree(vec3 w, out ivec3 index, out vec3 weight) {
    ivec2 size = textureSize(index_map, 0);
    float theta = acos(clamp(w.z, -1.0f, 1.0f));
    int x = min(int(azimuth(w) / (2.0f * kPi) * float(size.x)), size.x - 1);
    int y = clamp(int(theta / (0.5f * kPi) * float(size.y)), 0, size.y - 1);
    // indices are 8-bit codes of 0..n-1 (runtime/textures.cpp): round, never truncate
    index = ivec3(texelFetch(index_map, ivec2(x, y), 0).xyz * 255.0f + 0.5f);
    weight = texelFetch(index_weight_map, ivec2(x, y), 0).xyz;
}

// ---------------------------------------------------------------------------------------
// Projection and levels

// Rectified image point (x, y) in [0, 1]^2 of volume point p for BTF view `view`
// (projection.glsl projectToImage). Tiled: reduced into the image (periodImagePoint). A
// tiled package's images are one period of the surface (core/projection.h tiledProjection,
// s = 1): the reduction is then xy mod 1 and the entry point's image point is its original
// texture coordinates (thesis 4.3.1). Packages written before framed a tiled surface's
// projected volume box (s < 1), which the same reduction still reads.
vec2 imagePoint(int view, vec3 p) {
    vec3 a = texelFetch(projection_map, ivec2(0, view), 0).xyz;  // sx, sy, tx
    vec3 b = texelFetch(projection_map, ivec2(1, view), 0).xyz;  // ty, ox, oy
    vec2 xy = projectToImage(a.xy, vec2(a.z, b.x), b.yz, p);
    return isTiled() ? periodImagePoint(xy, a.xy) : xy;
}

// Whether view `view`'s images are exactly one period of a tiled surface (tiledProjection:
// sx = sy = 1, stored exactly), so that their pixels and every level whose texels tile the
// period evenly wrap around at the image border.
bool periodicImage(int view) {
    if (!isTiled()) return false;
    vec2 s = texelFetch(projection_map, ivec2(0, view), 0).xy;
    return s.x == 1.0f && s.y == 1.0f;
}

// Level-0 pixel coordinates (continuous; column from u = 0, row from the top) of an image
// point.
vec2 imagePixel(vec2 xy) {
    float r = float(btf_shape.z);
    return vec2(xy.x * r, (1.0f - xy.y) * r);
}

// The weights of texel group g at level k for level-0 pixel position `pixel`. `periodic`:
// the images are one period of a tiled surface (periodicImage). A level then wraps where its
// s_k texels of 2^k pixels cover exactly the R pixels of the period, i.e. while 2^k divides
// R (synth/pyramid.h: every level of a power-of-two R); a coarser level of an odd-sized
// parent has a narrower last texel and is clamped as a non-periodic image is.
vec4 levelWeights(int k, int g, vec2 pixel, bool periodic) {
    ivec4 tile = level_tile[k];
    int size = tile.z;
    bool wraps = periodic && (size << k) == btf_shape.z;
    if (hasFlag(kFlagLinearWeights) && wraps) {
        // Bilinear between the level's texel centres across the period's border, by hand: the
        // tile sits in an atlas, so the sampler cannot wrap it.
        vec2 pos = pixel / float(1 << k) - 0.5f;
        vec2 cell = floor(pos);
        vec2 f = pos - cell;
        // float mod is floored (GLSL's integer % is undefined for negative operands): the
        // cell left of / above the first texel centre is the period's last; exact on integers
        ivec2 i0 = ivec2(mod(cell, float(size)));
        ivec2 i1 = (i0 + 1) % size;
        ivec2 base = tile.xy + ivec2(g * size, 0);
        vec4 w00 = texelFetch(weight_map, base + ivec2(i0.x, i0.y), 0);
        vec4 w10 = texelFetch(weight_map, base + ivec2(i1.x, i0.y), 0);
        vec4 w01 = texelFetch(weight_map, base + ivec2(i0.x, i1.y), 0);
        vec4 w11 = texelFetch(weight_map, base + ivec2(i1.x, i1.y), 0);
        return mix(mix(w00, w10, f.x), mix(w01, w11, f.x), f.y);
    }
    if (hasFlag(kFlagLinearWeights)) {
        // Level-k texel i covers level-0 pixels [2^k i, 2^k (i + 1)): its centre is at
        // pixel / 2^k - 0.5 = i. Clamped to the tile's texel centres so the filter never
        // reaches a neighbouring tile.
        vec2 pos = clamp(pixel / float(1 << k) - 0.5f, vec2(0.0f), vec2(float(size - 1)));
        vec2 coord = (vec2(tile.xy) + vec2(float(g * size), 0.0f) + pos + 0.5f) /
                     vec2(textureSize(weight_map, 0));
        return textureLod(weight_map, coord, 0.0f);
    }
    int r = btf_shape.z;
    // periodic: pixel R (an image point of exactly 1) is pixel 0 of the next period
    ivec2 p0 = periodic ? ivec2(mod(floor(pixel), float(r)))
                        : clamp(ivec2(floor(pixel)), ivec2(0), ivec2(r - 1));
    ivec2 pk = min(p0 >> k, ivec2(size - 1));
    return texelFetch(weight_map, tile.xy + ivec2(g * size, 0) + pk, 0);
}

// sum over levels first..L-1 of sum_j d_kj e_kj (thesis eq. 4.1), level `first` scaled by
// first_weight (thesis 4.1.3), in YCbCr.
vec3 levelSum(int view, int light_index, vec2 pixel, int first, float first_weight) {
    bool periodic = periodicImage(view);
    vec3 ycc = vec3(0.0f);
    for (int k = first; k < btf_shape.x; ++k) {
        float level_weight = k == first ? first_weight : 1.0f;
        vec3 level = vec3(0.0f);
        for (int c = 0; c < 3; ++c) {
            // the component preset: groups wholly beyond it are skipped, lanes masked
            int used = min(group_count[c], (components[c] + 3) / 4);
            for (int n = 0; n < used; ++n) {
                int g = first_group[c] + n;
                ivec2 texel = ivec2(btf_directions.shape.y * k + light_index, btf_directions.shape.y * g + view);
                vec4 e = texelFetch(eigen_map, texel, 0);
                vec4 lanes = vec4(lessThan(ivec4(0, 1, 2, 3) + 4 * n, ivec4(components[c])));
                level[c] += dot(levelWeights(k, g, pixel, periodic) * lanes, e);
            }
        }
        ycc += level_weight * level;
    }
    return ycc;
}

vec3 meanAt(int view, int light_index) {
    return texelFetch(mean_map, ivec2(light_index, view), 0).xyz;
}

// The fitted mean (mean_fit.glsl) with the parameters of the mean_fit part (core/package.h
// meanFitImage: x = 0 ka, 1 kd, 2 ks, 3 (s, 0, 0)).
vec3 fittedMean(vec3 l, vec3 v) {
    vec3 ka = texelFetch(mean_fit_map, ivec2(0, 0), 0).xyz;
    vec3 kd = texelFetch(mean_fit_map, ivec2(1, 0), 0).xyz;
    vec3 ks = texelFetch(mean_fit_map, ivec2(2, 0), 0).xyz;
    float s = texelFetch(mean_fit_map, ivec2(3, 0), 0).x;
    return meanFit(ka, kd, ks, s, l, v);
}

// ---------------------------------------------------------------------------------------
// Algorithm 3 / 4: the BTF's radiance at volume point p (on the volume's surface: the ray's
// entry) toward unit view direction v under unit light direction l, at level of detail lod
// (>= 0; levels floor(lod)..L-1, the finest weighted 1 - fract(lod)).
//
// Thesis 4.1.3 weights the finest level by lod - floor(lod), which jumps from 1 to 0 as lod
// crosses each integer; 1 - (lod - floor(lod)) fades it out instead, continuously: all
// levels at lod 0 ("decompress all levels for lod = 0"), only the Gaussian level at lod =
// L - 1, the mean alone from lod = L on.
vec3 btfRadiance(vec3 p, vec3 v, vec3 l, float lod) {
    lod = clamp(lod, 0.0f, float(btf_shape.x));
    int first = int(floor(lod));
    float first_weight = 1.0f - (lod - float(first));
    vec3 ycc = vec3(0.0f);
#if defined(INTERP_FULL) || defined(INTERP_MEAN)
    ivec3 views, lights;
    vec3 view_weights, light_weights;
    nearestThree(v, views, view_weights);
    nearestThree(l, lights, light_weights);
#endif
#if defined(INTERP_FULL)
    // algorithm 4: all nine (view, light) pairs, each view with its own projection
    for (int i = 0; i < 3; ++i) {
        if (view_weights[i] <= 0.0f) continue;
        vec2 pixel = imagePixel(imagePoint(views[i], p));
        for (int j = 0; j < 3; ++j) {
            float w = view_weights[i] * light_weights[j];
            if (w <= 0.0f) continue;
            ycc += w * (meanAt(views[i], lights[j]) +
                        levelSum(views[i], lights[j], pixel, first, first_weight));
        }
    }
#else
    int view = nearestDirection(btf_directions, v);
    int light_index = nearestDirection(btf_directions, l);
#if defined(INTERP_MEAN)
    // Ma et al. 2005: only the mean interpolated, levels of the nearest pair
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            ycc += view_weights[i] * light_weights[j] * meanAt(views[i], lights[j]);
#elif defined(INTERP_FIT)
    ycc = fittedMean(l, v);
#else
    ycc = meanAt(view, light_index);
#endif
    ycc += levelSum(view, light_index, imagePixel(imagePoint(view, p)), first, first_weight);
#endif
    return ycbcrToRgb(ycc);
}

#endif  // BTF_BTF_COMMON_GLSL
