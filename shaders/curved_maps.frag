// Normal map (N, s_u), tangent map (T, s_v) and curvature map (k_u, k_v) of the base surface
// (runtime/base_maps.h). The interpolated unit vectors are renormalized; a blend of the unit
// vectors of one small triangle is never near zero length.
in vec3 v_normal;
in vec3 v_tangent;
in vec2 v_scale;
in vec2 v_curvature;

layout(location = 0) out vec4 out_normal;
layout(location = 1) out vec4 out_tangent;
layout(location = 2) out vec4 out_curvature;

void main() {
    out_normal = vec4(normalize(v_normal), v_scale.x);
    out_tangent = vec4(normalize(v_tangent), v_scale.y);
    out_curvature = vec4(v_curvature, 0.0f, 0.0f);
}
