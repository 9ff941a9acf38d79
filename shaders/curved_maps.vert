// Normal and tangent maps in texture space (thesis 4.3, fig. 4.4): each vertex of the base
// mesh is placed at its texture coordinate, so the rasterizer interpolates the base's frame
// over texture space (runtime/base_maps.h).
layout(std140, binding = 0) uniform Maps {
    vec4 range;  // xy: repeat (the texture range [0, repeat) fills the viewport)
};

layout(location = 0) in vec2 in_uv;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec3 in_tangent;
layout(location = 3) in vec2 in_scale;      // s_u, s_v
layout(location = 4) in vec2 in_curvature;  // k_u, k_v

out vec3 v_normal;
out vec3 v_tangent;
out vec2 v_scale;
out vec2 v_curvature;

void main() {
    v_normal = in_normal;
    v_tangent = in_tangent;
    v_scale = in_scale;
    v_curvature = in_curvature;
    gl_Position = vec4(2.0f * in_uv / range.xy - 1.0f, 0.0f, 1.0f);
}
