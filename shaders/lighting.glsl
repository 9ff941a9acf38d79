// Lighting models shared by the synthesizer (C++, through core/lighting.h) and the runtime
// shaders (GLSL): ambient + diffuse (Lambert, Oren-Nayar) + specular (Blinn-Phong,
// Cook-Torrance), thesis section 2.2.2 and 3.1.1, combined as thesis eq. 3.5.
//
// Conventions: n, l, v are unit vectors in tangent space; l points towards the light, v
// towards the viewer. A "reflectance" here is f_r * max(n.l, 0): the reflected radiance per
// unit light intensity E0. Every function returns finite values >= 0 for any unit n, l, v
// and parameters in their ranges (colours and F0 in [0, 1], sigma in [0, pi/2], s in
// [0, 1e4], m in [0, 1], E0 >= 0). Outside them, negative colours, F0, E0, s count as 0, F0
// above 1 as 1 and m below 1e-4 as 1e-4; large values stay finite unless their products
// overflow a float.
//
// Texture parameters (thesis section 3.1.1): td = RGB albedo rho + A = Oren-Nayar sigma
// (radians); ts = RGB (ks for Blinn-Phong, F0 for Cook-Torrance) + A = shininess s
// (Blinn-Phong) or Beckmann roughness m (Cook-Torrance).
#ifndef BTF_LIGHTING_GLSL
#define BTF_LIGHTING_GLSL

#include "prelude.glsl"

// Model numbers; equal to btf::DiffuseModel / btf::SpecularModel (checked in core/lighting.h).
#define DIFFUSE_NONE 0
#define DIFFUSE_LAMBERT 1
#define DIFFUSE_OREN_NAYAR 2
#define SPECULAR_NONE 0
#define SPECULAR_BLINN_PHONG 1
#define SPECULAR_COOK_TORRANCE 2

// Cosine floor for the Cook-Torrance 1 / (n.v) factor: keeps a view within 0.006 degrees of
// the horizon from dividing by ~0 (the value then stays below D / (pi * 1e-4)).
const float kLightingMinCos = 1e-4f;
// Beckmann roughness floor: m = 0 is a perfect mirror, whose D is a delta no float can hold;
// m = 1e-4 keeps D(0) = 1 / m^2 = 1e8.
const float kLightingMinRoughness = 1e-4f;
// Squared-length floor below which a sum or projection of unit vectors is treated as zero:
// its direction (half vector, azimuth) is not defined by float inputs (|x| < 1e-6).
const float kLightingTinySquared = 1e-12f;

// Oren-Nayar: Oren & Nayar 1994, "Generalization of Lambert's Reflectance Model"
// (SIGGRAPH 94), qualitative model, in the trigonometry-free form of thesis eq. 3.1-3.4:
//   reflectance = rho / pi * (n.l) * (A + B * max(0, cos(phi_v - phi_l)) * C)
//   A = 1 - 0.5 sigma^2 / (sigma^2 + 0.33), B = 0.45 sigma^2 / (sigma^2 + 0.09)
//   C = sin(theta_+) tan(theta_-) = sqrt((1 - (v.n)^2)(1 - (l.n)^2)) / max(v.n, l.n).
// The azimuth term: thesis eq. 3.1 writes (v - n(v.n)) . (l - n(l.n)), which equals
// sin(theta_v) sin(theta_l) cos(phi_v - phi_l) because the projections are not unit length.
// Oren & Nayar's model needs cos(phi_v - phi_l) itself, so we take the dot product of the
// NORMALIZED projections; the thesis's literal form would add a factor
// sin(theta_v) sin(theta_l) that weakens back-scattering everywhere but at grazing angles.
// Properties of the model itself (kept, measured in tests/core/lighting_test.cpp): its
// directional albedo rises towards A + B / 2 at grazing incidence, above 1 for
// sigma < 0.326 (at most 1.0152, sigma ~ 0.2); and for l = v it tends to rho B / pi, not 0,
// as both approach the horizon, so it jumps to 0 there.
// What the Oren-Nayar reflectance takes from the view and the texel alone: computed once
// for the many lights of a shading point (the synthesizer's 81), with the same operations
// as orenNayarReflectance performs for each, so the results are the same bit for bit.
struct OrenNayarView {
    float cos_v;
    float a, b;
    vec3 proj_v;
    float proj_v_len2;
    float sin2_v;
    vec3 rho;
};

BTF_INLINE OrenNayarView orenNayarView(vec3 n, vec3 v, vec4 td) {
    OrenNayarView p;
    float n_dot_v = dot(n, v);
    // rounding of unit vectors can give |n.x| slightly > 1: clamp so 1 - cos^2 >= 0 under
    // the square root; a view below the shading horizon (possible with interpolated normals)
    // is treated as grazing
    p.cos_v = clamp(n_dot_v, 0.0f, 1.0f);
    float sigma2 = td.w * td.w;
    // both denominators are >= 0.09 for any sigma
    p.a = 1.0f - 0.5f * sigma2 / (sigma2 + 0.33f);
    p.b = 0.45f * sigma2 / (sigma2 + 0.09f);
    p.proj_v = v - n * n_dot_v;
    p.proj_v_len2 = dot(p.proj_v, p.proj_v);
    p.sin2_v = 1.0f - p.cos_v * p.cos_v;
    p.rho = max(vec3(td), vec3(0.0f));
    return p;
}

// Blinn-Phong: Blinn 1977, "Models of Light Reflection for Computer Synthesized Pictures"
// (SIGGRAPH 77), specular lobe only, thesis eq. 2.7-2.8: f_r = ks (n.h)^s / (n.l), so
// reflectance = ks (n.h)^s for a light above the horizon. (This f_r is not reciprocal; the
// reflectance is symmetric in l and v.)
// Cook-Torrance: Cook & Torrance 1982, "A Reflectance Model for Computer Graphics" (ACM TOG
// 1(1)), with the Beckmann distribution (Beckmann & Spizzichino 1963, thesis eq. 2.11),
// Schlick's Fresnel approximation with v.h (Schlick 1994, "An Inexpensive BRDF Model for
// Physically-based Rendering", thesis eq. 2.12) and the V-cavity shadowing/masking term
// (Torrance & Sparrow 1967, as in Cook & Torrance 1982, thesis eq. 2.10).
// Thesis eq. 2.9 is ambiguous about its denominator; we follow Cook & Torrance 1982:
//   R_s = F D G / (pi (n.l)(n.v)),  so  reflectance = R_s (n.l) = F D G / (pi (n.v)).
// (With this D, without 1/pi, that is 4x the normalization of Walter et al. 2007; the
// directional albedo can exceed 1, as in the original.)
// Grazing view: G ~ 2 (n.h)(n.v) / (v.h) as n.v -> 0, so G / (n.v) tends to 2 (n.h) / (v.h);
// we evaluate G / (n.v) directly, which has that finite limit instead of 0 / 0.

// What the Cook-Torrance reflectance takes from the view and the texel alone (as
// OrenNayarView: once per shading point, the same operations, the same results).
struct CookTorranceView {
    bool below;  // the viewer is below the horizon: no lit facet is seen
    float cos_v, m2;
    vec3 f0;
    float cos_v_floor, inv_cos_v;
};

BTF_INLINE CookTorranceView cookTorranceView(vec3 n, vec3 v, vec4 ts) {
    CookTorranceView p;
    float n_dot_v = dot(n, v);
    // A viewer below the horizon sees no lit facet: the V-cavity masking G of eq. 2.10 is 0
    // there. This branch also covers v = -l (h undefined), since then n.v = -n.l < 0.
    // (n.v = 0 exactly takes the grazing limit below, G / (n.v) -> 2 (n.h) / (v.h).)
    p.below = n_dot_v < 0.0f;
    p.cos_v = min(n_dot_v, 1.0f);
    float m = max(ts.w, kLightingMinRoughness);
    p.m2 = m * m;
    // Schlick's F0 (thesis eq. 2.12) is a reflectance in [0, 1].
    p.f0 = clamp(vec3(ts), vec3(0.0f), vec3(1.0f));
    // The cosine floor of the 1 / (n.v) factor (see cookTorranceLight).
    p.cos_v_floor = max(p.cos_v, kLightingMinCos);
    p.inv_cos_v = 1.0f / p.cos_v_floor;
    return p;
}

// What depends on the light: Lambert, orenNayarLight, Blinn-Phong and cookTorranceLight,
// written once in the types of a light's quantities (shaders/prelude.glsl), so that C++
// also evaluates them for several lights at once, bit for bit as for one
// (core/lighting_lanes.h).
#include "lighting_light.glsl"

BTF_INLINE vec3 orenNayarReflectance(vec3 n, vec3 l, vec3 v, vec4 td) {
    return orenNayarLight(orenNayarView(n, v, td), n, l);
}

BTF_INLINE vec3 cookTorranceReflectance(vec3 n, vec3 l, vec3 v, vec4 ts) {
    return cookTorranceLight(cookTorranceView(n, v, ts), n, l, v);
}

// f_d * max(n.l, 0) per unit E0 for model DIFFUSE_*; td = albedo RGB + sigma.
BTF_INLINE vec3 diffuseReflectance(int model, vec3 n, vec3 l, vec3 v, vec4 td) {
    if (model == DIFFUSE_LAMBERT) return lambertReflectance(n, l, td);
    if (model == DIFFUSE_OREN_NAYAR) return orenNayarReflectance(n, l, v, td);
    return vec3(0.0f);
}

// f_s * max(n.l, 0) per unit E0 for model SPECULAR_*; ts = ks or F0 RGB + s or m.
BTF_INLINE vec3 specularReflectance(int model, vec3 n, vec3 l, vec3 v, vec4 ts) {
    if (model == SPECULAR_BLINN_PHONG) return blinnPhongReflectance(n, l, v, ts);
    if (model == SPECULAR_COOK_TORRANCE) return cookTorranceReflectance(n, l, v, ts);
    return vec3(0.0f);
}

// Radiance towards v (thesis eq. 3.5): ambient Ta, unlit, plus E0 times the diffuse and
// specular reflectances. ta = ambient RGB, e0 = light intensity (>= 0).
BTF_INLINE vec3 shade(int diffuse_model, int specular_model, vec3 n, vec3 l, vec3 v, vec3 ta,
                      vec4 td, vec4 ts, float e0) {
    vec3 reflected = diffuseReflectance(diffuse_model, n, l, v, td) +
                     specularReflectance(specular_model, n, l, v, ts);
    return max(ta, vec3(0.0f)) + max(e0, 0.0f) * reflected;
}

#endif  // BTF_LIGHTING_GLSL
