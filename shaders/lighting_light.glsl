// The parts of the lighting models that depend on the light (included by lighting.glsl; see
// there for the models and their conventions).
//
// Written in lfloat, lvec3 and lbool, the types of a light's quantities
// (shaders/prelude.glsl): in GLSL and in C++'s btf::glsl they are float, vec3 and bool, and
// these are the models' only definitions; core/lighting_lanes.h includes this file a second
// time with lanes of several lights, so the synthesizer evaluates its lights together. Hence
// no branches: every quantity is computed, and pick(condition, a, b) chooses at the end
// (where a condition makes a value meaningless, its inputs are replaced so that it stays
// finite). Each operation is the one a single light performs, in the same order, so a lane
// gives that light's result bit for bit. No include guard: C++ includes it into two
// namespaces (lighting.glsl's guard keeps it to one inclusion per namespace).

// Lambert (thesis eq. 2.2-2.3): f_r = rho / pi, reflectance = rho / pi * (n.l).
BTF_INLINE lvec3 lambertReflectance(vec3 n, lvec3 l, vec4 td) {
    lfloat cos_l = dot(n, l);
    lvec3 lit = max(vec3(td), vec3(0.0f)) * (kInvPi * min(cos_l, 1.0f));
    // light below the horizon does not reach the surface
    return pick(cos_l <= 0.0f, lvec3(0.0f), lit);
}

// orenNayarReflectance for light l, given the view's part.
BTF_INLINE lvec3 orenNayarLight(OrenNayarView p, vec3 n, lvec3 l) {
    lfloat n_dot_l = dot(n, l);
    lfloat cos_l = min(n_dot_l, 1.0f);  // clamped as cos_v, see orenNayarView

    // cos(phi_v - phi_l) from the tangent-plane projections; when either direction is
    // (within 1e-6) along the normal its azimuth is undefined, but then C ~ sin(theta) ~ 0
    // makes the term vanish, so 0 is the continuous choice
    lvec3 proj_l = l - n * n_dot_l;
    lfloat len2_product = p.proj_v_len2 * dot(proj_l, proj_l);
    lbool has_azimuth = len2_product > kLightingTinySquared * kLightingTinySquared;
    lfloat cos_phi = pick(
        has_azimuth,
        clamp(dot(p.proj_v, proj_l) / sqrt(pick(has_azimuth, len2_product, 1.0f)), -1.0f, 1.0f),
        0.0f);

    // C * (n.l), with n.l / max(v.n, l.n) in (0, 1] computed first: tan(theta_-) alone grows
    // without bound at grazing angles, the product with n.l stays <= 1
    lfloat sin_product = sqrt(p.sin2_v * (1.0f - cos_l * cos_l));
    lfloat c_cos_l = sin_product * (cos_l / max(p.cos_v, cos_l));

    lvec3 lit = p.rho * (kInvPi * (cos_l * p.a + p.b * max(cos_phi, 0.0f) * c_cos_l));
    // light below the horizon does not reach the surface
    return pick(n_dot_l <= 0.0f, lvec3(0.0f), lit);
}

// Blinn-Phong (see lighting.glsl): reflectance = ks (n.h)^s for a light above the horizon.
BTF_INLINE lvec3 blinnPhongReflectance(vec3 n, lvec3 l, vec3 v, vec4 ts) {
    lvec3 sum = l + v;
    lfloat len2 = dot(sum, sum);
    // v = -l: h is undefined. With the light above the horizon the viewer is then below it,
    // looking straight along the transmitted ray, where a reflection lobe sends nothing.
    lbool no_half = len2 < kLightingTinySquared;
    lfloat cos_h = dot(n, sum) / sqrt(pick(no_half, 1.0f, len2));
    // Light below the horizon does not reach the surface; h at or below the horizon: no lobe.
    // The latter also keeps pow's base > 0 (GLSL's pow is undefined for x < 0 and for x = 0,
    // y <= 0); min(., 1) absorbs rounding so x^s <= 1 for huge s.
    lbool dark = dot(n, l) <= 0.0f || no_half || cos_h <= 0.0f;
    float shininess = max(ts.w, 0.0f);
    lvec3 lit = max(vec3(ts), vec3(0.0f)) * pow(min(pick(dark, 1.0f, cos_h), 1.0f), shininess);
    return pick(dark, lvec3(0.0f), lit);
}

// cookTorranceReflectance for light l, given the view's part.
BTF_INLINE lvec3 cookTorranceLight(CookTorranceView p, vec3 n, lvec3 l, vec3 v) {
    lfloat n_dot_l = dot(n, l);
    lfloat cos_l = min(n_dot_l, 1.0f);

    // With n.l > 0 and n.v > 0, |l + v| >= n.l + n.v > 0; it underflows only when both
    // directions lie within 1e-6 of the horizon on opposite sides, where h is not defined by
    // float inputs: no highlight there.
    lvec3 sum = l + v;
    lfloat len2 = dot(sum, sum);
    lbool no_half = len2 < kLightingTinySquared;
    lfloat len = sqrt(pick(no_half, 1.0f, len2));
    lvec3 h = sum / len;
    // n.h >= (n.l + n.v) / 2 > 0 here; the floor keeps c^4 (in D's denominator) normal.
    // D is ~exp(-1e8 / m^2) = 0 at that floor for any m <= 1, so the floor never shows.
    lfloat cos_h = clamp(dot(n, h), kLightingMinCos, 1.0f);
    // v.h = l.h = |l + v| / 2 for unit l, v (>= 5e-7 after the test above). Not dot(v, h):
    // float l, v are unit only to ~1e-7, and v.h - l.h = (|v|^2 - |l|^2) / |l + v| grows as
    // v nears -l; this form is symmetric in l and v, as reciprocity needs. min() keeps
    // 1 - v.h >= 0 under rounding.
    lfloat cos_vh = min(0.5f * len, 1.0f);

    // Beckmann D = exp(-tan^2(alpha) / m^2) / (m^2 cos^4(alpha)), thesis eq. 2.11. The
    // exponent is <= 0, so exp never overflows. sin^2(alpha) comes from |n x h|^2, not from
    // 1 - (n.h)^2: near the peak that difference cancels to rounding noise (6e-8), which a
    // small m (1 / m^2 = 1e8) would turn into a wrong exponent of order 1.
    lvec3 n_cross_h = cross(n, h);
    lfloat sin2 = dot(n_cross_h, n_cross_h);
    lfloat c2 = cos_h * cos_h;
    lfloat d = exp(-sin2 / (c2 * p.m2)) / (p.m2 * c2 * c2);

    // Schlick F = F0 + (1 - F0)(1 - v.h)^5, thesis eq. 2.12.
    // The fifth power by multiplication: pow() of a (rounded) negative base is undefined.
    lfloat w = 1.0f - cos_vh;
    lfloat w2 = w * w;
    lvec3 fresnel = p.f0 + (vec3(1.0f) - p.f0) * (w2 * w2 * w);

    // G / (n.v) with G = min(1, 2 (n.h)(n.v) / (v.h), 2 (n.h)(n.l) / (v.h)) (eq. 2.10):
    //   = min(1 / (n.v), 2 (n.h) / (v.h) * min(1, (n.l) / (n.v))).
    // Only the 1 / (n.v) branch can grow without bound (both directions grazing); the cosine
    // floor caps it at 1e4.
    lfloat g_over_cos_v =
        min(p.inv_cos_v, 2.0f * cos_h / cos_vh * min(1.0f, cos_l / p.cos_v_floor));

    lvec3 lit = fresnel * (d * g_over_cos_v * kInvPi);
    // Light below the horizon does not reach the surface; a viewer below it sees no lit facet.
    return pick(n_dot_l <= 0.0f || p.below || no_half, lvec3(0.0f), lit);
}
