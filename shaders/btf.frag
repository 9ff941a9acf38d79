// BTF renderer (thesis 4.1) and the mixed relief/BTF renderer (thesis 4.2).
// Defines: one of INTERP_NEAREST, INTERP_MEAN, INTERP_FULL, INTERP_FIT; MIXED for the mix.
//
// The relief stepping runs in both modes: it decides the silhouette (a fragment whose ray
// misses the surface is discarded) and the depth. The BTF is looked up at the ray's entry
// into the volume, "the original points on the surface volume" (thesis 4.2), not at the hit.
// Mixed: relief for lod <= -1, BTF for lod >= 0, weights -lod and lod + 1 in between.
// The BTF's values are the synthesizer's, at the package's light intensity E0 (ambient
// included, so they cannot be rescaled to another E0).
#include "btf_common.glsl"
#if defined(ENVIRONMENT)
// the sky folded onto the light directions, and the directional light when on
#include "btf_environment.glsl"
#define BTF_RADIANCE btfLitRadiance
#else
#define BTF_RADIANCE btfRadiance
#endif

layout(location = 0) out vec4 frag_colour;

void main() {
    Ray ray = fragmentRay();
    SurfaceHit hit;
#if defined(MIXED)
    if (!traceSurface(ray, steps.y, hit)) discard;
#else
    // only hit or miss matters here (the BTF is looked up at the entry): no binary search
    if (!traceSurface(ray, 0, hit)) discard;
#endif
    vec3 v = -ray.direction;
    float lod = fragmentLod(hit.entry);
    vec3 colour;
#if defined(MIXED)
    if (lod <= -1.0f) {
        colour = reliefRadiance(hit, v);
    } else if (lod >= 0.0f) {
        colour = BTF_RADIANCE(hit.entry, v, light.xyz, lod);
    } else {
        colour = -lod * reliefRadiance(hit, v) +
                 (lod + 1.0f) * BTF_RADIANCE(hit.entry, v, light.xyz, 0.0f);
    }
#else
    colour = BTF_RADIANCE(hit.entry, v, light.xyz, lod);
#endif
    if (hasFlag(kFlagShowLod)) colour = lodColour(lod);
    frag_colour = vec4(colour, 1.0f);
    gl_FragDepth = windowDepth(hit.position);
}
