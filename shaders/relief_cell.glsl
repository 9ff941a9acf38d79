// The surface's reconstruction from the relief map (README, "Surface"), written once for the
// relief shaders (relief_common.glsl reliefCell and its callers) and for ReliefMap::cellAt,
// heightAt, normalAt and coneRatioAlong (core/relief_map.cpp, through core/shared_glsl.h):
// the cell holding (u, v), its triangulation with the diagonal from corner (0,0) to (1,1),
// the barycentric blend of the vertex normals and the cell's cone ratio along a ray.
// Texels as in core/relief_map.h: (height, cone ratio, sx, sy); row 0 is the v = 1 edge. The
// GPU's relief texture holds height and cone ratio only: the shaders derive sx, sy where a
// normal is taken (relief_common.glsl reliefShadingCell, with sampleSlope below).
#ifndef BTF_RELIEF_CELL_GLSL
#define BTF_RELIEF_CELL_GLSL

#include "prelude.glsl"

// The cell's corner texels, corner (a, b) a steps along u and b along v from corner (0, 0),
// and the local coordinates fu, fv in [0, 1].
struct Cell {
    vec4 t00, t10, t01, t11;
    float fu, fv;
};

// x in texel units along an axis of n samples: the samples c0, c1 around it and the weight f
// of c1. Non-tiled, the surface extends flat from its border (x clamped); tiled, x wraps.
BTF_INLINE void locateAxis(float x, int n, bool tiled, OUT(int) c0, OUT(int) c1, OUT(float) f) {
    if (!isFiniteValue(x)) x = 0.0f;  // keep every index inside the map, whatever the input
    if (tiled) {
        x -= floor(x / float(n)) * float(n);
        c0 = min(int(x), n - 1);  // x can round up to n
        f = clamp(x - float(c0), 0.0f, 1.0f);
        c1 = c0 + 1 == n ? 0 : c0 + 1;
    } else {
        x = clamp(x, 0.0f, float(n - 1));
        c0 = min(int(x), n - 2);
        f = x - float(c0);
        c1 = c0 + 1;
    }
}

// Texel row of grid row k (counted from v = 0) of `rows` rows: the sample at v = k / (H - 1)
// is row H - 1 - k; tiled, v = 1 - j / H puts v = k / H in row (H - k) mod H.
BTF_INLINE int reliefRow(int k, int rows, bool tiled) {
    if (tiled) return k == 0 ? 0 : rows - k;
    return rows - 1 - k;
}

// Distance in (u, v) between neighbouring samples along an axis of n samples.
BTF_INLINE float reliefSpacingAxis(int n, bool tiled) {
    return 1.0f / float(tiled ? n : n - 1);
}

// The cell of a map of `size` texels holding (u, v): texel (column, row) t0 of corner (0, 0),
// t1 of corner (1, 1) (corner (1, 0) is (t1.x, t0.y)), and the local coordinates.
BTF_INLINE void locateCell(vec2 uv, ivec2 size, bool tiled, OUT(ivec2) t0, OUT(ivec2) t1,
                           OUT(float) fu, OUT(float) fv) {
    int k0, k1;
    locateAxis(uv.x * float(tiled ? size.x : size.x - 1), size.x, tiled, t0.x, t1.x, fu);
    locateAxis(uv.y * float(tiled ? size.y : size.y - 1), size.y, tiled, k0, k1, fv);
    t0.y = reliefRow(k0, size.y, tiled);
    t1.y = reliefRow(k1, size.y, tiled);
}

// The triangulated surface in the cell: fu >= fv the triangle (0,0), (1,0), (1,1), else
// (0,0), (0,1), (1,1).
BTF_INLINE float triangulated(float h00, float h10, float h01, float h11, float fu, float fv) {
    if (fu >= fv) return h00 + fu * (h10 - h00) + fv * (h11 - h10);
    return h00 + fv * (h01 - h00) + fu * (h11 - h01);
}

// Height (height units) of the surface at the cell's local coordinates.
BTF_INLINE float cellHeight(Cell c) {
    return triangulated(c.t00.x, c.t10.x, c.t01.x, c.t11.x, c.fu, c.fv);
}

// Barycentric weights of (fu, fv) in its triangle, corners in the order (0,0), then (1,0)
// (fu >= fv) or (0,1), then (1,1).
BTF_INLINE vec3 cellWeights(float fu, float fv) {
    if (fu >= fv) return vec3(1.0f - fu, fu - fv, fv);
    return vec3(1.0f - fv, fv - fu, fu);
}

// The samples lo, hi whose heights give the slope at sample c of an axis of n samples:
// central differences, one-sided at a non-tiled border; tiled, lo and hi may be -1 and n
// (the caller wraps them). hi > lo always.
BTF_INLINE void slopeSamples(int c, int n, bool tiled, OUT(int) lo, OUT(int) hi) {
    lo = c - 1;
    hi = c + 1;
    if (!tiled) {
        lo = max(lo, 0);
        hi = min(hi, n - 1);
    }
}

// A texel's slope along one axis (volume units per unit u or v) from the heights a at lo and
// b at hi (height units), `spacing` the axis's sample spacing: what the relief map's slope
// channels hold (ReliefMap) and what the shader derives for a map stored without them.
BTF_INLINE float sampleSlope(float a, float b, int lo, int hi, float spacing, float depth) {
    return depth * (b - a) / (float(hi - lo) * spacing);
}

// The vertex normal of a texel: from its slopes (volume units), unit, z > 0.
BTF_INLINE vec3 vertexNormal(vec4 t) {
    return normalize(vec3(-t.z, -t.w, 1.0f));
}

// Shading normal: the vertex normals blended with the triangle's weights, normalized.
BTF_INLINE vec3 cellNormal(Cell c) {
    vec3 w = cellWeights(c.fu, c.fv);
    vec4 middle = c.fu >= c.fv ? c.t10 : c.t01;
    vec3 n = w.x * vertexNormal(c.t00) + w.y * vertexNormal(middle) + w.z * vertexNormal(c.t11);
    // a convex blend of unit vectors with z > 0 has z > 0: never zero length
    return normalize(n);
}

// The cone ratio traceRelief steps with in the cell along the unit horizontal `direction`:
// the corners' ratios, limited by 1 / rise of the cell's own triangles (core/relief_map.h
// coneRatioAlong says why). spacing: the sample spacings in u and v.
BTF_INLINE float cellConeRatio(Cell c, vec2 spacing, vec2 direction) {
    float ratio = min(min(c.t00.y, c.t10.y), min(c.t01.y, c.t11.y));
    float rise_low = (c.t10.x - c.t00.x) * direction.x / spacing.x +
                     (c.t11.x - c.t10.x) * direction.y / spacing.y;
    float rise_up = (c.t11.x - c.t01.x) * direction.x / spacing.x +
                    (c.t01.x - c.t00.x) * direction.y / spacing.y;
    float rise = max(rise_low, rise_up);
    // ratio <= 1, so only a rise steeper than 1 can lower it; 1 / rise is then finite
    if (rise > 1.0f) ratio = min(ratio, 1.0f / rise);
    return ratio;
}

#endif  // BTF_RELIEF_CELL_GLSL
