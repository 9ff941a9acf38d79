// Curved relief mapping (thesis 4.3, algorithm 5; Chen & Chang 2008, "Normal-based curved
// silhouette rendering"): the base frame from the texture-space maps, the bent ray marched
// through tangent space with constant steps and a binary search of the last one, the shadow
// ray, and the shading of a hit in world space. runtime/curved_renderer.h tells the story.
//
// Spaces. World: the camera's, the light's, the base's (core/base_surface.h). Volume: the
// texture-space point (u, v, h) with h = depth * height in tile units, the flat renderer's
// volume coordinates; locally the world point is P(u, v) + k h N(u, v), whose Jacobian is
// J = [s_u T, s_v B, k N] (T, B, N orthonormal on these bases). A world direction d moves
// the volume point at J^-1 d = (T.d / s_u, B.d / s_v, N.d / k) per world unit (algorithm 5
// line 7 with S = the inverse scaling factors); normals go the other way, J^-T.
#ifndef BTF_CURVED_COMMON_GLSL
#define BTF_CURVED_COMMON_GLSL

#include "relief_common.glsl"

// Mirrors runtime/curved_renderer.h's CurvedUniforms (std140).
layout(std140, binding = kCurvedBlockBinding) uniform Curved {
    vec4 curved_base;      // xy repeat, z height scale k (world per volume unit), w shell height
    vec4 curved_march;     // x step (relief texels along u or v), y steps per volume depth
    ivec4 curved_options;  // x 1: v ends at poles (sphere), y 1: BTF frame at the hit,
                           // z 1: scaling factors at the ray's height, w 1: BTF looked up
                           // at the hit
};

layout(binding = TEX_BASE_NORMAL) uniform sampler2D base_normal_map;
layout(binding = TEX_BASE_TANGENT) uniform sampler2D base_tangent_map;
layout(binding = TEX_BASE_CURVATURE) uniform sampler2D base_curvature_map;

struct TangentFrame {
    vec3 n, t, b;  // world, orthonormal, b = n x t (algorithm 5 line 5)
    vec2 scale;    // world length per unit of u, v (at the height asked for)
};

float heightScale() {
    return curved_base.z;
}

// The frame at (u, v) and volume height h, from the bilinearly filtered maps
// (runtime/base_maps.h). The interpolated tangent is made orthogonal to the interpolated
// normal again. With curved_options.z the scaling factors follow the parallel surface at h:
// s (1 + k_n k h), kept >= 5% of the base's (beyond a concave side's focal distance the
// parallel surface folds over; the volume is far thinner than that on the shapes here).
TangentFrame tangentFrame(vec2 uv, float h) {
    vec2 coord = uv / curved_base.xy;
    vec4 a = textureLod(base_normal_map, coord, 0.0f);
    vec4 b = textureLod(base_tangent_map, coord, 0.0f);
    TangentFrame f;
    // the maps hold unit vectors blended over at most 4 texels a few degrees apart: never
    // near zero length, but a default keeps a broken map from producing NaN
    f.n = dot(a.xyz, a.xyz) > 1e-12f ? normalize(a.xyz) : vec3(0.0f, 0.0f, 1.0f);
    vec3 t = b.xyz - dot(b.xyz, f.n) * f.n;
    f.t = dot(t, t) > 1e-12f
              ? normalize(t)
              : normalize(cross(abs(f.n.x) < 0.9f ? vec3(1.0f, 0.0f, 0.0f) : vec3(0.0f, 1.0f, 0.0f),
                                f.n));
    f.b = cross(f.n, f.t);
    f.scale = vec2(a.w, b.w);
    if (curved_options.z != 0) {
        vec2 curvature = textureLod(base_curvature_map, coord, 0.0f).xy;
        f.scale *= max(1.0f + curvature * (heightScale() * h), vec2(0.05f));
    }
    // s_u vanishes at the sphere's poles (texel centres never lie on them, but bilinear
    // weights can come close): a floor keeps T.d / s_u finite
    f.scale = max(f.scale, vec2(1e-6f));
    return f;
}

// J^-1 d: volume units per world unit along world direction d.
vec3 volumeVelocity(TangentFrame f, vec3 d) {
    return vec3(dot(f.t, d) / f.scale.x, dot(f.b, d) / f.scale.y, dot(f.n, d) / heightScale());
}

// A volume-space normal (relief_common.glsl cellNormal, cellGeometricNormal) in world space:
// J^-T n. Unit length out.
vec3 worldNormal(TangentFrame f, vec3 n) {
    vec3 w = (n.x / f.scale.x) * f.t + (n.y / f.scale.y) * f.b + (n.z / heightScale()) * f.n;
    // n.z > 0 for the height field's normals: w has a positive N part, never zero
    return normalize(w);
}

// A world direction as a unit direction of the volume (the BTF's directions are the flat
// volume's): J^-1 w, normalized (J^-1 is invertible, w unit: never zero).
vec3 volumeDirection(TangentFrame f, vec3 w) {
    return normalize(volumeVelocity(f, w));
}

// The sphere's v ends at the poles: a point past one is the point mirrored back across it on
// the opposite meridian (u + repeat.x / 2). The torus is periodic in both: the maps and the
// height field wrap by themselves.
vec2 wrapPoles(vec2 uv) {
    if (curved_options.x == 0) return uv;
    float top = curved_base.y;
    if (uv.y < 0.0f) return vec2(uv.x + 0.5f * curved_base.x, -uv.y);
    if (uv.y > top) return vec2(uv.x + 0.5f * curved_base.x, 2.0f * top - uv.y);
    return uv;
}

// Height of volume point p above the height field (volume units; <= 0: inside the solid).
float surfaceGap(vec3 p) {
    return p.z - volumeDepth() * heightAt(p.xy);
}

// World length of one step from a point whose volume velocity is `velocity`: the step
// moves at most curved_march.x relief texels along u or v and depth / curved_march.y along h
// (a constant step in texture space, as algorithm 5's STEPSIZE).
float stepLength(vec3 velocity) {
    vec2 texels = vec2(textureSize(relief_map, 0));
    float along_uv = max(abs(velocity.x) * texels.x, abs(velocity.y) * texels.y) / curved_march.x;
    float along_h = abs(velocity.z) * curved_march.y / max(volumeDepth(), 1e-6f);
    // the velocity is J^-1 of a unit vector, never zero: the max is > 0
    return 1.0f / max(max(along_uv, along_h), 1e-20f);
}

struct CurvedMarch {
    vec3 p;         // the hit (volume point)
    float s;        // world distance from the start to the hit
    vec3 entry;     // where the ray first reached h = depth (the top of the volume)
    float s_entry;  // world distance from the start to the entry
    float error;    // half the final bracket (world units)
};

// Algorithm 5: marches world direction d from volume point p0 until it meets the height field
// (true) or climbs above h_top, or runs out of `max_steps` steps (false). The last step is
// halved `binary_steps` times on the straight volume segment it spans.
bool marchCurved(vec3 p0, vec3 d, float h_top, int max_steps, int binary_steps, out CurvedMarch m) {
    float depth = volumeDepth();
    m.p = p0;
    m.s = 0.0f;
    m.entry = vec3(p0.xy, min(p0.z, depth));
    m.s_entry = 0.0f;
    m.error = 0.0f;
    if (surfaceGap(p0) <= 0.0f) return true;
    bool entered = p0.z <= depth;
    vec3 p = p0;
    float s = 0.0f;
    for (int n = 0; n < max_steps; ++n) {
        TangentFrame f = tangentFrame(p.xy, p.z);
        vec3 velocity = volumeVelocity(f, d);
        float ds = stepLength(velocity);
        vec3 q = p + ds * velocity;     // unwrapped: the segment p -> q is straight
        if (q.z > h_top) return false;  // back out of the volume
        if (!entered && q.z <= depth) {
            // p.z > depth >= q.z: the division is by > 0
            float t = (p.z - depth) / (p.z - q.z);
            m.entry = vec3(wrapPoles(mix(p.xy, q.xy, t)), depth);
            m.s_entry = s + t * ds;
            entered = true;
        }
        if (surfaceGap(vec3(wrapPoles(q.xy), q.z)) <= 0.0f) {
            float lo = 0.0f, hi = 1.0f;
            for (int k = 0; k < binary_steps; ++k) {
                float mid = 0.5f * (lo + hi);
                vec3 x = mix(p, q, mid);
                if (surfaceGap(vec3(wrapPoles(x.xy), x.z)) <= 0.0f) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            float t = 0.5f * (lo + hi);
            vec3 x = mix(p, q, t);
            m.p = vec3(wrapPoles(x.xy), x.z);
            m.s = s + t * ds;
            m.error = 0.5f * (hi - lo) * ds;
            if (!entered) {  // a hit within the shell's margin, above h = depth: rounding
                m.entry = vec3(m.p.xy, depth);
                m.s_entry = m.s;
            }
            return true;
        }
        p = vec3(wrapPoles(q.xy), q.z);
        s += ds;
    }
    return false;
}

// ---------------------------------------------------------------------------------------
// Hits, shadows and shading

struct CurvedHit {
    vec3 p;      // volume point of the hit
    vec3 world;  // world point of the hit (on the fragment's straight world ray)
    vec3 entry;  // volume point of the entry into the volume (h = depth)
    vec3 entry_world;
    TangentFrame frame;  // base frame under the hit, at its height
    vec3 ns, ng;         // world shading and geometric normals
    vec3 ng_volume;      // volume-space geometric normal
    float error;         // world units
};

// The fragment's ray from its shell point (world `start`, texture coordinates `uv`).
bool traceCurvedSurface(vec3 start, vec2 uv, vec3 d, int binary_steps, out CurvedHit hit) {
    CurvedMarch m;
    float h_shell = curved_base.w;
    if (!marchCurved(vec3(uv, h_shell), d, h_shell, steps.x, binary_steps, m)) return false;
    hit.p = m.p;
    hit.world = start + m.s * d;
    hit.entry = m.entry;
    hit.entry_world = start + m.s_entry * d;
    hit.frame = tangentFrame(m.p.xy, m.p.z);
    Cell c = reliefShadingCell(m.p.xy);
    hit.ng_volume = cellGeometricNormal(c);
    hit.ns = worldNormal(hit.frame, cellNormal(c));
    hit.ng = worldNormal(hit.frame, hit.ng_volume);
    hit.error = m.error;
    return true;
}

// 1 when the directional light `l` (world, unit) reaches the hit, 0 when the height field is
// in the way: the shadow ray marches toward the light the same way, from just above the hit,
// until it leaves the top of the volume (lit) or meets the field (shadowed); out of steps
// counts as lit, as for the flat renderer's shadow rays. Object-scale shadows (one part of
// the torus on another) lie outside the volume and are not traced (thesis 4.3 neither).
float curvedLightVisibility(CurvedHit hit, vec3 l) {
    if (!hasFlag(kFlagShadows)) return 1.0f;
    // behind the hit triangle's plane: the solid (the sign of ng . l is that of the volume
    // normal against J^-1 l)
    if (dot(hit.ng, l) <= 0.0f) return 0.0f;
    float depth = volumeDepth();
    if (hit.p.z >= volume.w * depth) return 1.0f;  // nothing is above the highest point
    // Lift straight up (a height field is always left that way), by the tracer's rayLift and
    // at least twice the hit's own bracket, in volume units.
    float lift = max(rayLift(depth), 2.0f * hit.error / heightScale());
    CurvedMarch m;
    return marchCurved(hit.p + vec3(0.0f, 0.0f, lift), l, depth, steps.z, 0, m) ? 0.0f : 1.0f;
}

// Radiance toward `view` (world, unit) of a hit: thesis eq. 3.5 in world space.
vec3 curvedReliefRadiance(CurvedHit hit, vec3 view) {
    vec3 ta = sampleGrid(ambient_map, hit.p.xy).xyz;
    vec4 td = sampleGrid(diffuse_map, hit.p.xy);
    vec4 ts = sampleGrid(specular_map, hit.p.xy);
    vec3 l = light.xyz;
    float e0 = light.w;
    // every reflectance carries max(n.l, 0): no light, no shadow ray
    if (dot(hit.ns, l) > 0.0f) e0 *= curvedLightVisibility(hit, l);
    return shade(models.x, models.y, hit.ns, l, view, ta, td, ts, e0);
}

// Level of detail at the entry (thesis eq. 4.2 as relief_common.glsl fragmentLod), with the
// distance measured in tiles: lod_params hold R x the pixel footprint per (u, v) unit, and
// one tile spans sqrt(s_u s_v) world units there.
float curvedLod(vec3 entry_world, TangentFrame f) {
    if (hasFlag(kFlagForcedLod)) return lod_params.w;
    float distance = length(entry_world - eye.xyz);
    float tile = sqrt(f.scale.x * f.scale.y);  // >= 1e-6 (tangentFrame's floor)
    // max(): a zero footprint (a point at the eye) has no finite logarithm
    return log2(max((distance * lod_params.x + lod_params.y) / tile, 1e-20f)) + lod_params.z;
}

#endif  // BTF_CURVED_COMMON_GLSL
