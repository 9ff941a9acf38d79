// Bilinear sampling of a texture on the height field's grid (README, Conventions -> Surface):
// texel (i, j) of a W x H texture sits at u = i / (W - 1), v = 1 - j / (H - 1), clamped to
// the border texels beyond the unit square; tiled, at u = i / W, v = 1 - j / H with period
// 1. Texture::sample (C++, through core/shared_glsl.h) and the shaders' sampleGrid both
// sample this way, so the synthesizer's and the renderer's Ta, Td, Ts agree.
#ifndef BTF_GRID_GLSL
#define BTF_GRID_GLSL

#include "prelude.glsl"

// One axis of n texels: t runs along the texel order (u for columns, 1 - v for rows). The
// texels to blend are i0 and i1, with weight f of i1, in [0, 1].
BTF_INLINE void gridAxis(float t, int n, bool tiled, OUT(int) i0, OUT(int) i1, OUT(float) f) {
    if (tiled) {
        // texel i at t = i / n: x = t n, wrapped into [0, n)
        float x = (t - floor(t)) * float(n);
        i0 = min(int(x), n - 1);  // x can round up to n
        f = x - float(i0);
        i1 = (i0 + 1) % n;
    } else {
        // texel i at t = i / (n - 1), clamped to the border texels
        float x = clamp(t, 0.0f, 1.0f) * float(max(n - 1, 0));
        i0 = min(int(x), max(n - 2, 0));
        f = min(x - float(i0), 1.0f);
        i1 = min(i0 + 1, n - 1);
    }
}

// The four texels around (u, v) of a texture of `size` texels: columns i0.x, i1.x, rows
// (file rows, row 0 at v = 1) i0.y, i1.y, with weights f of the i1 ones.
BTF_INLINE void gridCell(vec2 uv, ivec2 size, bool tiled, OUT(ivec2) i0, OUT(ivec2) i1,
                         OUT(vec2) f) {
    float u = uv.x, v = uv.y;
    // a non-finite coordinate would become an out-of-range index: take it as 0
    if (!isFiniteValue(u)) u = 0.0f;
    if (!isFiniteValue(v)) v = 0.0f;
    gridAxis(u, size.x, tiled, i0.x, i1.x, f.x);
    // clamp(1 - v) equals 1 - clamp(v) for every finite v: 1 - v rounds into [0, 1] there
    gridAxis(1.0f - v, size.y, tiled, i0.y, i1.y, f.y);
}

// One channel's bilinear blend of the cell's corner values t00, t10 (row i0.y) and t01, t11
// (row i1.y).
BTF_INLINE float gridBlend(float t00, float t10, float t01, float t11, vec2 f) {
    float top = t00 + f.x * (t10 - t00);
    float bottom = t01 + f.x * (t11 - t01);
    return top + f.y * (bottom - top);
}

#ifndef __cplusplus
// The sample of a texture uploaded as is (file row j = GL row j, runtime/textures.h), by hand
// from texelFetch so that the weights are exact floats as on the CPU.
vec4 gridSample(sampler2D map, vec2 uv, bool tiled) {
    ivec2 i0, i1;
    vec2 f;
    gridCell(uv, textureSize(map, 0), tiled, i0, i1, f);
    vec4 t00 = texelFetch(map, i0, 0), t10 = texelFetch(map, ivec2(i1.x, i0.y), 0);
    vec4 t01 = texelFetch(map, ivec2(i0.x, i1.y), 0), t11 = texelFetch(map, i1, 0);
    vec4 result;
    for (int k = 0; k < 4; ++k) result[k] = gridBlend(t00[k], t10[k], t01[k], t11[k], f);
    return result;
}
#endif

#endif  // BTF_GRID_GLSL
