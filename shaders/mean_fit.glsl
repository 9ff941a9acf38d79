// The fitted mean ABRDF: the 10-parameter Blinn-Phong model of thesis eq. 3.12 (after Ma et
// al. 2005, fitted to all of Y, Cb, Cr as thesis 3.3.2 does), evaluated by the package
// reconstruction and the fit's table in C++ (evalMeanFit, through core/shared_glsl.h) and by
// the BTF renderer's fit mode (btf_common.glsl fittedMean).
#ifndef BTF_MEAN_FIT_GLSL
#define BTF_MEAN_FIT_GLSL

#include "prelude.glsl"

// mu(l, v) = ka + kd (n.l) + ks (n.h)^s with n = (0, 0, 1), h = normalize(l + v), for unit
// tangent-space l, v and s >= 1; vectors hold (Y, Cb, Cr). n.l and n.h are clamped to
// [0, 1]: a light below the horizon adds no diffuse term, and pow needs a base >= 0.
BTF_INLINE vec3 meanFit(vec3 ka, vec3 kd, vec3 ks, float s, vec3 l, vec3 v) {
    float n_dot_l = clamp(l.z, 0.0f, 1.0f);
    vec3 sum = l + v;
    float len = length(sum);
    // l = -v has no half vector; n is the limit of h for v and l both near the normal and a
    // finite choice otherwise (the 81 directions never meet this case)
    vec3 h = len > 1e-6f ? sum / len : vec3(0.0f, 0.0f, 1.0f);
    float n_dot_h = clamp(h.z, 0.0f, 1.0f);
    return ka + kd * n_dot_l + ks * pow(n_dot_h, s);
}

#endif  // BTF_MEAN_FIT_GLSL
