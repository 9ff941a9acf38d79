// Relief renderer (thesis 3.1.2, 4.2): relaxed cone stepping + binary search along the
// fragment's ray, a shadow ray toward the light, shading by lighting.glsl. Fragments whose ray
// misses the surface are discarded (silhouettes).
#include "relief_common.glsl"

layout(location = 0) out vec4 frag_colour;

void main() {
    Ray ray = fragmentRay();
    SurfaceHit hit;
    if (!traceSurface(ray, steps.y, hit)) discard;
    vec3 colour = reliefRadiance(hit, -ray.direction);
    if (hasFlag(kFlagShowLod)) colour = lodColour(fragmentLod(hit.entry));
    frag_colour = vec4(colour, 1.0f);
    gl_FragDepth = windowDepth(hit.position);
}
