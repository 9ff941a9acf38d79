// The rectifying projection (core/projection.h, thesis 3.2) from a volume point to its BTF
// image point, written once for the BTF shaders' imagePoint (btf_common.glsl) and for
// RectifyingProjection::apply (through core/shared_glsl.h).
#ifndef BTF_PROJECTION_GLSL
#define BTF_PROJECTION_GLSL

#include "prelude.glsl"

// Volume point p = (u, v, h) -> image point (x, y): x = sx (u - tx h) + ox,
// y = sy (v - ty h) + oy, with s = (sx, sy), t = (tx, ty), o = (ox, oy).
BTF_INLINE vec2 projectToImage(vec2 s, vec2 t, vec2 o, vec3 p) {
    return vec2(s.x * (p.x - t.x * p.z) + o.x, s.y * (p.y - t.y * p.z) + o.y);
}

// A tiled surface's image point reduced into its image (s = (sx, sy), each <= 1): p + (m, n,
// 0) is the same surface point for integers m, n, moving the image point by (m sx, n sy). A
// point that already lands in the image stays; any other is moved into the middle period,
// [0.5 - s / 2, 0.5 + s / 2), inside [0, 1]. With s = 1 (tiledProjection) this is xy mod 1.
BTF_INLINE vec2 periodImagePoint(vec2 xy, vec2 s) {
    for (int axis = 0; axis < 2; ++axis) {
        if (xy[axis] < 0.0f || xy[axis] > 1.0f)
            xy[axis] -= s[axis] * floor((xy[axis] - 0.5f) / s[axis] + 0.5f);
    }
    return xy;
}

#endif  // BTF_PROJECTION_GLSL
