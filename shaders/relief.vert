// One triangle covering the viewport: every pixel gets a fragment, which casts its own ray into
// the surface volume (relief_common.glsl) and is discarded where the ray misses, so the
// silhouette comes from the relief stepping, not from proxy geometry.
void main() {
    vec2 corner = vec2(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID & 2) * 2 - 1));
    gl_Position = vec4(corner, 0.0f, 1.0f);
}
