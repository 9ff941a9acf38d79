// Curved base surfaces (thesis 4.3, 4.3.1, 4.2): relief, BTF or mixed rendering of the shell
// fragment's bent ray (curved_common.glsl). Defines: CURVED_RELIEF, CURVED_BTF or
// CURVED_MIXED; with the last two one of INTERP_NEAREST, INTERP_MEAN, INTERP_FULL,
// INTERP_FIT (btf_common.glsl); CURVED_FLAT_REFERENCE with CURVED_BTF: the exact flat
// relief the BTF lookup stands for instead of the BTF (CurvedOptions::flat_reference).
//
// As on the flat volume, the marching always decides the silhouette and the depth, and the
// BTF is looked up at the ray's entry into the volume with the original texture coordinates
// (thesis 4.3.1) or at the hit (curved_options.w, runtime/curved_renderer.h BtfPoint); the
// view and light are expressed in the volume's coordinates through the base frame at the
// entry (or under the hit, curved_options.y).
#if defined(CURVED_BTF) || defined(CURVED_MIXED)
#include "btf_common.glsl"
#endif
#include "curved_common.glsl"

in vec3 v_world;
in vec2 v_uv;

layout(location = 0) out vec4 frag_colour;

#if defined(CURVED_BTF) || defined(CURVED_MIXED)
// The BTF holds lights above the horizon only, up to theta = 85 degrees (the last ring). A
// light below the local horizon leaves the ambient term; from the horizon up to the last
// ring the BTF's value fades in with cos(theta_l), which is what the irradiance does.
vec3 curvedBtfRadiance(CurvedHit hit, vec3 view, float lod) {
    TangentFrame f = curved_options.y != 0 ? hit.frame : tangentFrame(hit.entry.xy, hit.entry.z);
    vec3 v = volumeDirection(f, view);
    vec3 l = volumeDirection(f, light.xyz);
    const float kCosLastRing = 0.0871557427f;  // cos(85 degrees)
    float fade = clamp(l.z / kCosLastRing, 0.0f, 1.0f);
    vec3 ambient = sampleGrid(ambient_map, hit.entry.xy).xyz;
    if (fade <= 0.0f) return ambient;
    vec3 point = curved_options.w != 0 ? hit.p : hit.entry;
    return mix(ambient, btfRadiance(point, v, l, lod), fade);
}
#endif

#if defined(CURVED_FLAT_REFERENCE)
// What an exact BTF (neither compressed nor filtered) would show for this lookup: the flat
// volume's relief mapping (relief_common.glsl, the synthesizer's surface) traced along the
// lookup's view from the point the lookup projects to, shaded under the lookup's light, as
// the synthesizer renders the BTF's images. Against the curved relief it measures the
// inconsistency of thesis 5.5 that comes from the curvature alone (bent rays, turning frames).
vec3 flatReference(CurvedHit hit) {
    bool at_hit = curved_options.w != 0;
    TangentFrame f = curved_options.y != 0 ? hit.frame : tangentFrame(hit.entry.xy, hit.entry.z);
    vec3 v = volumeDirection(f, -fragmentRay().direction);
    vec3 l = volumeDirection(f, light.xyz);
    // the view must descend into the volume; the BTF's directions end at the horizon too
    v.z = max(v.z, 1e-3f);
    v = normalize(v);
    float depth = volumeDepth();
    // the top point whose flat ray along v passes through the lookup point
    vec3 p = at_hit ? hit.p : hit.entry;
    vec3 entry = vec3(p.xy + (depth - p.z) / v.z * v.xy, depth);
    float t, lo, hi;
    if (!traceRelief(entry, -v, kHuge, steps.x, steps.y, t, lo, hi))
        return sampleGrid(ambient_map, hit.entry.xy).xyz;  // crawled out of steps: unlit
    SurfaceHit s;
    s.entry = entry;
    s.position = entry - t * v;
    s.error = 0.5f * (hi - lo);
    s.wall = -1;
    Cell c = reliefShadingCell(s.position.xy);
    s.ns = cellNormal(c);
    s.ng = cellGeometricNormal(c);
    vec3 ta = sampleGrid(ambient_map, s.position.xy).xyz;
    vec4 td = sampleGrid(diffuse_map, s.position.xy);
    vec4 ts = sampleGrid(specular_map, s.position.xy);
    float e0 = light.w;
    if (dot(s.ns, l) > 0.0f) e0 *= lightVisibility(s, l);
    return shade(models.x, models.y, s.ns, l, v, ta, td, ts, e0);
}
#endif

void main() {
    vec3 d = fragmentRay().direction;
    CurvedHit hit;
#if defined(CURVED_BTF) && !defined(CURVED_FLAT_REFERENCE)
    // only hit or miss matters for a lookup at the entry: no binary search then
    if (!traceCurvedSurface(v_world, v_uv, d, curved_options.w != 0 ? steps.y : 0, hit)) discard;
#else
    if (!traceCurvedSurface(v_world, v_uv, d, steps.y, hit)) discard;
#endif
    vec3 view = -d;
    TangentFrame entry_frame = tangentFrame(hit.entry.xy, hit.entry.z);
    float lod = curvedLod(hit.entry_world, entry_frame);
    vec3 colour;
#if defined(CURVED_RELIEF)
    colour = curvedReliefRadiance(hit, view);
#elif defined(CURVED_FLAT_REFERENCE)
    colour = flatReference(hit);
#elif defined(CURVED_BTF)
    colour = curvedBtfRadiance(hit, view, lod);
#else
    if (lod <= -1.0f) {
        colour = curvedReliefRadiance(hit, view);
    } else if (lod >= 0.0f) {
        colour = curvedBtfRadiance(hit, view, lod);
    } else {
        colour = -lod * curvedReliefRadiance(hit, view) +
                 (lod + 1.0f) * curvedBtfRadiance(hit, view, 0.0f);
    }
#endif
    if (hasFlag(kFlagShowLod)) colour = lodColour(lod);
    frag_colour = vec4(colour, 1.0f);
    gl_FragDepth = windowDepth(hit.world);
}
