// The windowed viewer's display pass (runtime/viewer/viewer.cpp): shows the renderers' float image
// (linear radiance, A = coverage) with an exposure and sRGB encoding, over a grey background
// where no surface was hit. Drawn with relief.vert's full-viewport triangle; the image is the
// window's size times `scale` (the render scale, <= 1), shown nearest-neighbour. Define:
// DISPLAY_UNIT, the image's texture unit.
layout(binding = DISPLAY_UNIT) uniform sampler2D image;
uniform float exposure;   // linear factor, 2^stops
uniform int encode_srgb;  // 1: sRGB transfer function (IEC 61966-2-1), 0: linear as PNG files
uniform vec3 background;  // display value where A = 0
uniform vec2 scale;       // image size / window size

layout(location = 0) out vec4 frag_colour;

vec3 srgbEncode(vec3 c) {
    // IEC 61966-2-1: linear segment below 0.0031308, power 1/2.4 above
    vec3 low = 12.92f * c;
    vec3 high = 1.055f * pow(c, vec3(1.0f / 2.4f)) - 0.055f;
    return mix(low, high, greaterThan(c, vec3(0.0031308f)));
}

void main() {
    ivec2 texel_xy = min(ivec2(gl_FragCoord.xy * scale), textureSize(image, 0) - 1);
    vec4 texel = texelFetch(image, texel_xy, 0);
    // clamp first: pow() of a negative value is undefined, and the display holds [0, 1]
    vec3 colour = clamp(texel.rgb * exposure, 0.0f, 1.0f);
    if (encode_srgb != 0) colour = srgbEncode(colour);
    frag_colour = vec4(mix(background, colour, clamp(texel.a, 0.0f, 1.0f)), 1.0f);
}
