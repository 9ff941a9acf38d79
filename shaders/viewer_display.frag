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
// The environment behind the surface (runtime/environment.h): a lat-long RGB map (row 0 at
// the zenith, column 0 at phi = 0), seen along each pixel's ray; below the horizon the
// grey background stands for the ground.
layout(binding = SKY_UNIT) uniform sampler2D sky_map;
uniform int sky_on;
uniform mat4 sky_inv_view_proj;  // the surface camera's clip -> volume
uniform float sky_rotation;      // radians about +z
uniform vec2 window_size;

layout(location = 0) out vec4 frag_colour;

vec3 srgbEncode(vec3 c) {
    // IEC 61966-2-1: linear segment below 0.0031308, power 1/2.4 above
    vec3 low = 12.92f * c;
    vec3 high = 1.055f * pow(c, vec3(1.0f / 2.4f)) - 0.055f;
    return mix(low, high, greaterThan(c, vec3(0.0031308f)));
}

// The sky's radiance along this pixel's ray, or -1 below the horizon.
vec3 skyRadiance() {
    vec2 ndc = 2.0f * gl_FragCoord.xy / window_size - 1.0f;
    vec4 a = sky_inv_view_proj * vec4(ndc, -1.0f, 1.0f);
    vec4 b = sky_inv_view_proj * vec4(ndc, 1.0f, 1.0f);
    vec3 d = normalize(b.xyz / b.w - a.xyz / a.w);
    if (d.z <= 0.0f) return vec3(-1.0f);
    const float two_pi = 6.28318530718f;
    float phi = mod(atan(d.y, d.x) - sky_rotation, two_pi);
    ivec2 size = textureSize(sky_map, 0);
    int x = min(int(phi / two_pi * float(size.x)), size.x - 1);
    int y = min(int(acos(clamp(d.z, -1.0f, 1.0f)) / 3.14159265359f * float(size.y)), size.y - 1);
    return texelFetch(sky_map, ivec2(x, y), 0).rgb;
}

void main() {
    ivec2 texel_xy = min(ivec2(gl_FragCoord.xy * scale), textureSize(image, 0) - 1);
    vec4 texel = texelFetch(image, texel_xy, 0);
    // clamp first: pow() of a negative value is undefined, and the display holds [0, 1]
    vec3 colour = clamp(texel.rgb * exposure, 0.0f, 1.0f);
    if (encode_srgb != 0) colour = srgbEncode(colour);
    vec3 behind = background;
    if (sky_on != 0) {
        vec3 sky = skyRadiance();
        if (sky.x >= 0.0f) {
            behind = clamp(sky * exposure, 0.0f, 1.0f);
            if (encode_srgb != 0) behind = srgbEncode(behind);
        }
    }
    frag_colour = vec4(mix(behind, colour, clamp(texel.a, 0.0f, 1.0f)), 1.0f);
}
