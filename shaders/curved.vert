// The shell of a curved base (runtime/curved_renderer.h): world-space vertices on the top of
// the volume, pushed out by the tessellation's chord error, with their texture coordinates.
// Each fragment marches its own ray from there (curved.frag).

#include "shared_constants.glsl"

// The first member of relief_common.glsl's Frame block; a block of its own name, because the
// vertex stage cannot include relief_common.glsl (gl_FragCoord).
layout(std140, binding = kFrameBlockBinding) uniform FrameHead {
    mat4 view_proj;  // world -> clip
}
frame_head;

layout(location = 0) in vec3 in_position;  // world
layout(location = 1) in vec2 in_uv;        // texture coordinates (tile units)

out vec3 v_world;
out vec2 v_uv;

void main() {
    v_world = in_position;
    v_uv = in_uv;
    gl_Position = frame_head.view_proj * vec4(in_position, 1.0f);
}
