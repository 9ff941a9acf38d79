// Relief mapping of the surface volume: the frame uniforms, the surface reconstruction from the
// relief map (the SAME surface the synthesizer's Embree mesh triangulates, README "Surface"),
// relaxed cone stepping + binary search, the shadow ray and relief shading.
//
// Relaxed cone stepping: Policarpo & Oliveira 2008, "Relaxed Cone Stepping for Relief
// Mapping", GPU Gems 3 ch. 18, with the corrected cone ratios of thesis section 3.1.2
// (algorithm 2); the stepping is core/relief_trace.cpp's traceRelief with the rules of
// relief_step.glsl, which both compile, and the cell lookup is relief_cell.glsl, which
// ReliefMap::cellAt / heightAt / normalAt / coneRatioAlong compile. Shading: thesis eq. 3.5 through lighting.glsl, with synth/trace.cpp's
// visibility rules (light behind the hit triangle's plane or a shadow-ray hit: unlit).
//
// Texture conventions (runtime/textures.h): every package part is uploaded as is, file row y
// = GL texel row y, and read with texelFetch, so "row" below is the file's row (row 0 = the
// v = 1 edge). Relief texels are the height image's grid (core/relief_map.h) and Ta, Td, Ts
// follow grid.glsl, which Texture::sample compiles too: texel row j sits at v = 1 - j / (H - 1),
// or v = 1 - j / H (mod 1) when tiled. The one exception: with kFlagMipmap, Ta, Td and Ts are
// read trilinearly with textureGrad (sampleColour), whose normalized coordinates are
// converted from (u, v) under that same convention.
//
// Units: (u, v) texture space (the unit square is one tile), h volume height = depth * height.
#ifndef BTF_RELIEF_COMMON_GLSL
#define BTF_RELIEF_COMMON_GLSL

#include "grid.glsl"
#include "lighting.glsl"
#include "relief_cell.glsl"
#include "relief_step.glsl"
#include "shared_constants.glsl"
#if defined(ENVIRONMENT)
#include "environment_block.glsl"
#endif

// Mirrors runtime/surface_pass.h's FrameUniforms (std140).
layout(std140, binding = kFrameBlockBinding) uniform Frame {
    mat4 view_proj;      // volume (u, v, h) -> clip
    mat4 inv_view_proj;  // clip -> volume
    vec4 eye;            // xyz the eye point (perspective; the lod's distance), w = 1 perspective
    vec4 light;          // xyz unit vector toward the light (tangent space), w = E0
    vec4 volume;         // x depth, y patch side E (0 = unbounded tiled), z min, w max height
    vec4 lod_params;     // lod = log2(max(distance * x + y, tiny)) + z, or w when forced
    ivec4 models;        // x diffuse model, y specular model, z flags kFlag*, w BTF resolution R
    ivec4 steps;         // x cone steps, y binary steps, z shadow cone steps
    ivec4 viewport;      // xy framebuffer size in pixels
    ivec4 components;    // xyz: eigen-ABRDFs summed for Y, Cb, Cr (component preset)
};

layout(binding = TEX_RELIEF) uniform sampler2D relief_map;
layout(binding = TEX_AMBIENT) uniform sampler2D ambient_map;
layout(binding = TEX_DIFFUSE) uniform sampler2D diffuse_map;
layout(binding = TEX_SPECULAR) uniform sampler2D specular_map;

bool hasFlag(int flag) {
    return (models.z & flag) != 0;
}
bool isTiled() {
    return hasFlag(kFlagTiled);
}
float volumeDepth() {
    return volume.x;
}
float patchSide() {
    return volume.y;
}

// ---------------------------------------------------------------------------------------
// Surface reconstruction: relief_cell.glsl (ReliefMap::cellAt and friends) on the relief map

vec2 reliefSpacing() {
    ivec2 size = textureSize(relief_map, 0);
    return vec2(reliefSpacingAxis(size.x, isTiled()), reliefSpacingAxis(size.y, isTiled()));
}

Cell reliefCell(vec2 uv) {
    ivec2 t0, t1;
    Cell c;
    locateCell(uv, textureSize(relief_map, 0), isTiled(), t0, t1, c.fu, c.fv);
    c.t00 = texelFetch(relief_map, t0, 0);
    c.t10 = texelFetch(relief_map, ivec2(t1.x, t0.y), 0);
    c.t01 = texelFetch(relief_map, ivec2(t0.x, t1.y), 0);
    c.t11 = texelFetch(relief_map, t1, 0);
    return c;
}

// Slopes (sx, sy) of relief texel t (column, row), derived from the heights as ReliefMap's
// slope channels are (relief_cell.glsl sampleSlope): the texture holds height and cone only.
vec2 reliefSlopes(ivec2 t) {
    ivec2 size = textureSize(relief_map, 0);
    bool tiled = isTiled();
    vec2 spacing = reliefSpacing();
    int lo, hi;
    slopeSamples(t.x, size.x, tiled, lo, hi);
    float a = texelFetch(relief_map, ivec2((lo + size.x) % size.x, t.y), 0).x;
    float b = texelFetch(relief_map, ivec2(hi % size.x, t.y), 0).x;
    float sx = sampleSlope(a, b, lo, hi, spacing.x, volumeDepth());
    int k = reliefRow(t.y, size.y, tiled);  // the grid row (reliefRow is its own inverse)
    slopeSamples(k, size.y, tiled, lo, hi);
    a = texelFetch(relief_map, ivec2(t.x, reliefRow((lo + size.y) % size.y, size.y, tiled)), 0).x;
    b = texelFetch(relief_map, ivec2(t.x, reliefRow(hi % size.y, size.y, tiled)), 0).x;
    return vec2(sx, sampleSlope(a, b, lo, hi, spacing.y, volumeDepth()));
}

// reliefCell with the corners' slopes, for the shading normal (cellNormal).
Cell reliefShadingCell(vec2 uv) {
    ivec2 t0, t1;
    Cell c = reliefCell(uv);
    float fu, fv;
    locateCell(uv, textureSize(relief_map, 0), isTiled(), t0, t1, fu, fv);
    c.t00.zw = reliefSlopes(t0);
    c.t10.zw = reliefSlopes(ivec2(t1.x, t0.y));
    c.t01.zw = reliefSlopes(ivec2(t0.x, t1.y));
    c.t11.zw = reliefSlopes(t1);
    return c;
}

float heightAt(vec2 uv) {
    return cellHeight(reliefCell(uv));
}

// Plane normal of the triangle holding (fu, fv), volume units, pointing up (out of the solid),
// as the mesh's geometric normal.
vec3 cellGeometricNormal(Cell c) {
    vec2 spacing = reliefSpacing();
    float d = volumeDepth();
    float du, dv;
    if (c.fu >= c.fv) {
        du = (c.t10.x - c.t00.x) * d / spacing.x;
        dv = (c.t11.x - c.t10.x) * d / spacing.y;
    } else {
        du = (c.t11.x - c.t01.x) * d / spacing.x;
        dv = (c.t01.x - c.t00.x) * d / spacing.y;
    }
    return normalize(vec3(-du, -dv, 1.0f));
}

// ---------------------------------------------------------------------------------------
// Textures on the height grid: grid.glsl, clamped or wrapped as the frame says.
vec4 sampleGrid(sampler2D map, vec2 uv) {
    return gridSample(map, uv, isTiled());
}

// ---------------------------------------------------------------------------------------
// Rays

struct Ray {
    vec3 origin;     // volume units
    vec3 direction;  // unit
};

// The ray through window position `frag` (pixels, gl_FragCoord's units): unprojected near
// and far points.
Ray windowRay(vec2 frag) {
    vec2 ndc = 2.0f * frag / vec2(viewport.xy) - 1.0f;
    vec4 a = inv_view_proj * vec4(ndc, -1.0f, 1.0f);
    vec4 b = inv_view_proj * vec4(ndc, 1.0f, 1.0f);
    Ray r;
    r.origin = a.xyz / a.w;
    r.direction = normalize(b.xyz / b.w - r.origin);
    return r;
}

// The ray through the centre of this fragment.
Ray fragmentRay() {
    return windowRay(gl_FragCoord.xy);
}

// Window depth of a volume point, for gl_FragDepth.
float windowDepth(vec3 p) {
    vec4 clip = view_proj * vec4(p, 1.0f);
    return clamp(0.5f * clip.z / clip.w + 0.5f, 0.0f, 1.0f);
}

// Relaxed cone stepping + binary search (traceRelief). entry (u, v, h) inside the volume,
// direction (any length, direction.z < 0). Stops at t_limit (in direction's units) or where
// the ray leaves the volume: the bottom, or the side of the patch [0, E]^2 when bounded.
// Returns true on a hit with the final bracket [t_lo, t_hi] (t_hit its middle).
// Unlike the CPU reference, which knows the unit square only and refuses an entry outside
// it, this bounds the path by the patch and leaves the entry to the callers, which clamp it.
bool traceRelief(vec3 entry, vec3 direction, float t_limit, int cone_steps, int binary_steps,
                 out float t_hit, out float t_lo, out float t_hi) {
    t_hit = 0.0f;
    t_lo = 0.0f;
    t_hi = 0.0f;
    if (!steppableRay(entry, direction)) return false;
    float depth = volumeDepth();
    // height units: z / depth (depth > 0 here; the flat depth-0 case never steps)
    vec3 p0 = vec3(entry.xy, entry.z / depth);
    vec3 d = vec3(direction.xy, direction.z / depth);
    float t_bottom = max(0.0f, p0.z / -d.z);
    if (!isFiniteValue(t_bottom)) return false;
    float t_end = min(t_bottom, t_limit);
    float side = patchSide();
    if (side > 0.0f) t_end = max(squareExit(p0, d, side, t_end), 0.0f);
    float run = length(d.xy);
    vec2 horizontal = run > 0.0f ? d.xy / run : vec2(0.0f);
    float fall = -d.z;
    vec2 spacing = reliefSpacing();
    float min_dt = minConeStep(run, fall, min(spacing.x, spacing.y));
    float t_prev = 0.0f;
    float t = 0.0f;
    for (int n = 0;; ++n) {
        vec3 p = p0 + t * d;
        Cell c = reliefCell(p.xy);
        float gap = rayHeight(t, t_bottom, p.z) - cellHeight(c);
        if (gap <= 0.0f) {
            if (n == 0) return true;
            float lo = t_prev, hi = t;
            for (int b = 0; b < binary_steps; ++b) {
                float mid = 0.5f * (lo + hi);
                vec3 q = p0 + mid * d;
                float g = rayHeight(mid, t_bottom, q.z) - heightAt(q.xy);
                if (g <= 0.0f) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            t_lo = lo;
            t_hi = hi;
            t_hit = 0.5f * (lo + hi);
            return true;
        }
        if (n >= cone_steps || t >= t_end) return false;
        float dt = coneStep(cellConeRatio(c, spacing, horizontal), gap, run, fall, min_dt);
        t_prev = t;
        t = min(t + dt, t_end);
    }
    return false;
}

// Where a ray enters the volume: the box [0, E]^2 x [0, depth] (E = patch side), or the slab
// 0 <= h <= depth when unbounded. face: 0..3 the sides u = 0, u = E, v = 0, v = E; 4 the
// top (or the ray starts inside); 5 the bottom.
bool enterVolume(Ray r, out float t_enter, out int face) {
    float depth = volumeDepth();
    float side = patchSide();
    float t0 = -kHuge, t1 = kHuge;
    face = 4;
    int axes = side > 0.0f ? 3 : 1;
    for (int n = 0; n < axes; ++n) {
        int axis = n == 0 ? 2 : n - 1;  // height first: ties go to the top face
        float lo = 0.0f, hi = axis == 2 ? depth : side;
        float o = r.origin[axis], d = r.direction[axis];
        if (abs(d) < 1e-12f) {
            // parallel to this slab: inside it or never
            if (o < lo || o > hi) return false;
            continue;
        }
        // entering through the low plane when moving up, the high one when moving down
        // (decided by the sign, so a depth-0 slab is entered through its top)
        float t_in = ((d > 0.0f ? lo : hi) - o) / d;
        float t_out = ((d > 0.0f ? hi : lo) - o) / d;
        int face_in = axis == 2 ? (d > 0.0f ? 5 : 4) : 2 * axis + (d > 0.0f ? 0 : 1);
        if (t_in > t0) {
            t0 = t_in;
            face = face_in;
        }
        t1 = min(t1, t_out);
    }
    if (t0 > t1 || t1 < 0.0f) return false;
    if (t0 < 0.0f) {
        t0 = 0.0f;  // the camera is inside the volume
        face = 4;
    }
    t_enter = t0;
    return true;
}

// ---------------------------------------------------------------------------------------
// Primary hits

struct SurfaceHit {
    vec3 entry;     // where the ray enters the volume (the BTF renderer's lookup point)
    vec3 position;  // the hit (volume units)
    vec3 ng;        // geometric normal (out of the solid)
    vec3 ns;        // shading normal
    int wall;       // -1 height field, 0..3 side wall u = 0, u = E, v = 0, v = E
    float error;    // half the final bracket along the ray (volume units)
};

const vec3 kWallNormals[4] = vec3[4](vec3(-1.0f, 0.0f, 0.0f), vec3(1.0f, 0.0f, 0.0f),
                                     vec3(0.0f, -1.0f, 0.0f), vec3(0.0f, 1.0f, 0.0f));

// The first surface point along the fragment's ray; false for a miss (silhouettes).
// binary_steps: halvings of the last cone step (0 when only hit or miss matters).
bool traceSurface(Ray r, int binary_steps, out SurfaceHit hit) {
    float t_enter;
    int face;
    hit.wall = -1;
    hit.error = 0.0f;
    if (!enterVolume(r, t_enter, face) || face == 5) return false;
    vec3 entry = r.origin + t_enter * r.direction;
    float side = patchSide();
    // rounding can put the entry a hair outside the patch; the stepping needs it inside
    if (side > 0.0f) entry.xy = clamp(entry.xy, vec2(0.0f), vec2(side));
    if (face == 4) entry.z = min(entry.z, volumeDepth());
    hit.entry = entry;
    float depth = volumeDepth();
    if (depth <= 0.0f) {
        // depth 0: the volume is the plane h = 0 itself
        hit.position = vec3(entry.xy, 0.0f);
        hit.ng = hit.ns = vec3(0.0f, 0.0f, 1.0f);
        return true;
    }
    if (face < 4 && entry.z <= depth * heightAt(entry.xy)) {
        // below the border profile: the block's side wall (README, "Surface")
        hit.wall = face;
        hit.position = entry;
        hit.ng = hit.ns = kWallNormals[face];
        return true;
    }
    float t, lo, hi;
    if (!traceRelief(entry, r.direction, kHuge, steps.x, binary_steps, t, lo, hi)) return false;
    hit.position = entry + t * r.direction;
    hit.error = 0.5f * (hi - lo);
    Cell c = reliefShadingCell(hit.position.xy);
    hit.ns = cellNormal(c);
    hit.ng = cellGeometricNormal(c);
    return true;
}

// ---------------------------------------------------------------------------------------
// Mipmapped colour textures (kFlagMipmap): ordinary mipmapping of a relief-mapped surface.
// The footprint is the pixel's on the horizontal plane through the ray's entry into the
// volume (for a top-face entry, exactly the screen-space derivative of the entry point), not
// that of the hit: the hit jumps across occlusion edges from pixel to pixel, the plane does
// not. It is computed from the neighbouring pixels' rays rather than with dFdx, which is
// undefined after discard and in the non-uniform control flow of the stepping loops.

// (u, v) where the ray through window position `frag` crosses the plane h = height.
vec2 planeCrossing(vec2 frag, float height) {
    Ray r = windowRay(frag);
    // a ray (nearly) parallel to the plane meets it far away: |dz| >= 1e-6 keeps the
    // footprint finite (huge, so the coarsest level: the texture's average)
    float dz = r.direction.z;
    dz = abs(dz) < 1e-6f ? (dz < 0.0f ? -1e-6f : 1e-6f) : dz;
    return r.origin.xy + (height - r.origin.z) / dz * r.direction.xy;
}

// d(u, v)/dx and d(u, v)/dy of the pixel at the fragment, on the plane through `entry`:
// central differences over one pixel (exact for the orthographic rectified camera).
void entryFootprint(vec3 entry, out vec2 duv_dx, out vec2 duv_dy) {
    vec2 f = gl_FragCoord.xy;
    duv_dx = 0.5f * (planeCrossing(f + vec2(1.0f, 0.0f), entry.z) -
                     planeCrossing(f - vec2(1.0f, 0.0f), entry.z));
    duv_dy = 0.5f * (planeCrossing(f + vec2(0.0f, 1.0f), entry.z) -
                     planeCrossing(f - vec2(0.0f, 1.0f), entry.z));
}

// Trilinear textureGrad of a colour texture at uv with footprint duv_dx, duv_dy, in
// sampleGrid's texel convention. Sample (column i, row j) is texel i, j of level 0, at GL
// coordinate s = (i + 0.5) / W, t = (j + 0.5) / H (file row j = GL row j, runtime/textures.h):
// non-tiled i = u (W - 1), j = (1 - v) (H - 1), so s = (u (W - 1) + 0.5) / W, and bilinear
// filtering between texel centres with CLAMP_TO_EDGE is sampleGrid's; tiled i = u W,
// j = (1 - v) H, so s = u + 0.5 / W with REPEAT. Level 0 therefore reproduces sampleGrid (up
// to the sampler's weight precision) and the chain's box filters stay centred on it.
vec4 sampleColour(sampler2D map, vec2 uv, vec2 duv_dx, vec2 duv_dy) {
    vec2 size = vec2(textureSize(map, 0));
    // texel steps per unit u and per unit v (v runs against the rows)
    vec2 scale = isTiled() ? vec2(1.0f) : max(size - 1.0f, vec2(0.0f)) / size;
    vec2 st = isTiled() ? vec2(uv.x, 1.0f - uv.y) + 0.5f / size
                        : (vec2(uv.x, 1.0f - uv.y) * (size - 1.0f) + 0.5f) / size;
    vec2 flip = vec2(1.0f, -1.0f);
    return textureGrad(map, st, duv_dx * scale * flip, duv_dy * scale * flip);
}

// ---------------------------------------------------------------------------------------
// Shadows and shading

// 1 when the light reaches the height-field point `hit`, 0 when the surface is in the way
// (synth/trace.cpp's rules: only height-field points are occludable; nothing lies above the
// highest point).
float lightVisibility(SurfaceHit hit, vec3 l) {
    if (hit.wall >= 0 || !hasFlag(kFlagShadows) || hasFlag(kFlagFlat)) return 1.0f;
    if (dot(hit.ng, l) <= 0.0f) return 0.0f;  // behind the triangle's plane: the solid
    float depth = volumeDepth();
    if (hit.position.z >= volume.w * depth) return 1.0f;
    // Lift off the surface as the tracer does (rayLift), and at least twice the hit's own
    // search error, so the shadow ray cannot start below its own triangle.
    float lift = max(rayLift(depth), 2.0f * hit.error);
    vec3 q = hit.position + hit.ng * lift;
    // A hit on (or within rounding of) a concave crease or vertex: the lift along one
    // triangle's normal can end under a steeper neighbour, inside the solid, and the shadow
    // ray would meet that neighbour. Lifting straight up always leaves a height field.
    if (q.z <= depth * heightAt(q.xy)) q = hit.position + vec3(0.0f, 0.0f, lift);
    float t, lo, hi;
    if (l.z > 1e-6f) {
        // Trace from the light's side down to q with the same stepping as primary rays: the
        // relaxed cones are built for descending rays. Start where the segment q -> light
        // leaves the volume (top, or a side of a bounded patch).
        float s = (depth - q.z) / l.z;
        float side = patchSide();
        if (side > 0.0f) s = squareExit(q, l, side, s);
        s = max(s, 0.0f);
        vec3 start = q + s * l;
        if (side > 0.0f) start.xy = clamp(start.xy, vec2(0.0f), vec2(side));
        return traceRelief(start, -l, s, steps.z, 0, t, lo, hi) ? 0.0f : 1.0f;
    }
    // A light at or below the horizon: the shadow ray descends (or runs level) from q and is
    // blocked by whatever it meets before leaving the volume.
    vec3 dir = vec3(l.xy, min(l.z, -1e-6f));
    return traceRelief(q, dir, kHuge, steps.z, 0, t, lo, hi) ? 0.0f : 1.0f;
}

#if defined(ENVIRONMENT)
// The environment on the BTF's discretization (runtime/environment.h): each light direction
// of the set with its share E_i of the sky, one shadow ray each, as the synthesizer's
// discretized image sums them (synth/env_trace.h).
vec3 environmentReflection(SurfaceHit hit, vec3 view, vec4 td, vec4 ts) {
    vec3 sum = vec3(0.0f);
    for (int i = 0; i < kDirectionCount; ++i) {
        vec3 e = env_irradiance[i].xyz;
        vec3 l = env_direction[i].xyz;
        // no light from this share, or the unlit side: no shadow ray
        if (e == vec3(0.0f) || dot(hit.ns, l) <= 0.0f) continue;
        if (lightVisibility(hit, l) == 0.0f) continue;
        sum += e * (diffuseReflectance(models.x, hit.ns, l, view, td) +
                    specularReflectance(models.y, hit.ns, l, view, ts));
    }
    return sum;
}
#endif

// Radiance toward `view` (unit, toward the viewer) of a surface hit: thesis eq. 3.5.
vec3 reliefRadiance(SurfaceHit hit, vec3 view) {
    vec2 uv = hit.position.xy;
    if (!isTiled()) uv = clamp(uv, 0.0f, 1.0f);  // walls: textures of the border texel
    vec3 ta;
    vec4 td, ts;
    if (hasFlag(kFlagMipmap)) {
        vec2 duv_dx, duv_dy;
        entryFootprint(hit.entry, duv_dx, duv_dy);
        ta = sampleColour(ambient_map, uv, duv_dx, duv_dy).xyz;
        td = sampleColour(diffuse_map, uv, duv_dx, duv_dy);
        ts = sampleColour(specular_map, uv, duv_dx, duv_dy);
    } else {
        ta = sampleGrid(ambient_map, uv).xyz;
        td = sampleGrid(diffuse_map, uv);
        ts = sampleGrid(specular_map, uv);
    }
    vec3 l = light.xyz;
    float e0 = light.w;
    // every reflectance carries max(n.l, 0): no light, no shadow ray
    if (e0 > 0.0f && dot(hit.ns, l) > 0.0f) e0 *= lightVisibility(hit, l);
    vec3 colour = shade(models.x, models.y, hit.ns, l, view, ta, td, ts, e0);
#if defined(ENVIRONMENT)
    colour += environmentReflection(hit, view, td, ts);
#endif
    return colour;
}

// ---------------------------------------------------------------------------------------
// Level of detail (thesis eq. 4.2): lod = log2(distance) + bias, the bias chosen so that
// lod 0 shows the finest pyramid level's R pixels across the unit square at normal
// incidence (thesis 4.1.3): lod_params.x = R * (pixel footprint per unit distance) for a
// perspective camera, lod_params.y = R * pixel footprint for an orthographic one, so that
// distance * x + y = R / (pixels per unit length).
float fragmentLod(vec3 point) {
    if (hasFlag(kFlagForcedLod)) return lod_params.w;
    float distance = length(point - eye.xyz);
    // max(): a zero footprint (a point at the eye) has no finite logarithm
    return log2(max(distance * lod_params.x + lod_params.y, 1e-20f)) + lod_params.z;
}

// False colour for a lod value: blue (relief, lod <= -1), cyan, green (lod 0), yellow, red,
// magenta (lod >= 4).
vec3 lodColour(float lod) {
    const vec3 colours[6] =
        vec3[6](vec3(0.0f, 0.0f, 1.0f), vec3(0.0f, 1.0f, 1.0f), vec3(0.0f, 1.0f, 0.0f),
                vec3(1.0f, 1.0f, 0.0f), vec3(1.0f, 0.0f, 0.0f), vec3(1.0f, 0.0f, 1.0f));
    float x = clamp(lod + 1.0f, 0.0f, 4.999f);
    int i = int(x);
    return mix(colours[i], colours[i + 1], x - float(i));
}

#endif  // BTF_RELIEF_COMMON_GLSL
