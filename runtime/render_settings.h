// What a frame of the runtime renders: mode, interpolation, light, level of detail and step
// counts. Shared by the renderers, btf-view (headless and windowed) and btf-check.
#pragma once

#include "core/error.h"

#include <glm/glm.hpp>

#include <array>
#include <optional>
#include <string>

namespace btf {

// Thesis chapter 4: relief mapping (3.1.2), the BTF (4.1) or the LoD mix of both (4.2).
enum class RenderMode { Relief, Btf, Mixed };

// Direction interpolation of the BTF (thesis 4.1.4, algorithm 4): nearest view and light;
// the mean interpolated over the 3 x 3 nearest pairs, levels nearest ("mean-only"); mean and
// levels over all 9 pairs ("full"); the fitted Blinn-Phong mean at the exact directions,
// levels nearest ("fit", needs a package with btf:mean = fit).
enum class Interpolation { Nearest, Mean, Full, Fit };

// How the weight map is read between its texels. Nearest: each level's texel holding the
// pixel, which is how the pyramid's levels add up (coarser levels nearest-upsampled,
// core/package.h reconstructImage). Linear: bilinear within each level's tile (smoother
// close-ups; no longer the package's own reconstruction).
enum class WeightFilter { Nearest, Linear };

// How the relief renderer reads Ta / Td / Ts. None: bilinear at the hit from the finest
// texels, as the synthesizer does (core/scene.h Texture::sample). Mipmap: ordinary trilinear
// mipmapping at the hit, the mip level chosen from the pixel's footprint on the horizontal
// plane through the ray's entry into the volume (relief_common.glsl sampleColour). Either way
// only the colours are filtered: shadows, occlusion and normals stay one ray per pixel,
// which is what the BTF's prefiltering adds (thesis 5.1, issue 6 "Filtering correctness").
enum class TextureFilter { None, Mipmap };

struct RenderSettings {
    RenderMode mode = RenderMode::Mixed;
    Interpolation interpolation = Interpolation::Full;
    WeightFilter weight_filter = WeightFilter::Nearest;
    TextureFilter texture_filter = TextureFilter::None;
    glm::vec3 light{0.0f, 0.0f, 1.0f};  // toward the light, tangent space, unit
    float light_intensity = -1.0f;      // E0; < 0: the package's btf:light_intensity
    bool shadows = true;                // and only if the package's scene had them
    std::optional<float> lod;           // forced lod everywhere (else from the distance)
    float lod_bias = 0.0f;              // added to the distance-based lod
    bool show_lod = false;              // false-colour lod instead of radiance
    // Relief stepping (core/relief_map.h traceRelief): relaxed cone steps and halvings for
    // primary rays, cone steps for shadow rays. A ray still above the surface after
    // cone_steps counts as a miss (primary) or as lit (shadow).
    // 1024: a ray that has not met the surface after 256 steps is almost always crawling along
    // it (measured by btf-check: 256 left coverage gaps on objects/text, 1024 none, at no
    // measurable frame-time cost since only those rays take the extra steps).
    int cone_steps = 1024;
    int binary_steps = 16;
    int shadow_steps = 1024;
    // A tiled surface is drawn as a patch of repeat x repeat tiles (1 for non-tiled ones).
    int repeat = 1;
    // Component preset: at most this many eigen-ABRDFs per channel (Y, Cb, Cr) are summed,
    // e.g. 8/2/2 of a 16/4/4 package (thesis table 5.2); < 0: all the package has.
    std::array<int, 3> components{-1, -1, -1};
};

inline const char* modeName(RenderMode m) {
    switch (m) {
        case RenderMode::Relief:
            return "relief";
        case RenderMode::Btf:
            return "btf";
        case RenderMode::Mixed:
            return "mixed";
    }
    return "mixed";
}

inline const char* interpolationName(Interpolation i) {
    switch (i) {
        case Interpolation::Nearest:
            return "nearest";
        case Interpolation::Mean:
            return "mean";
        case Interpolation::Full:
            return "full";
        case Interpolation::Fit:
            return "fit";
    }
    return "full";
}

inline RenderMode parseMode(const std::string& s) {
    if (s == "relief") return RenderMode::Relief;
    if (s == "btf") return RenderMode::Btf;
    if (s == "mixed") return RenderMode::Mixed;
    throw Error("--mode: unknown mode '" + s + "' (relief, btf or mixed)");
}

inline Interpolation parseInterpolation(const std::string& s) {
    if (s == "nearest") return Interpolation::Nearest;
    if (s == "mean") return Interpolation::Mean;
    if (s == "full") return Interpolation::Full;
    if (s == "fit") return Interpolation::Fit;
    throw Error("--interp: unknown interpolation '" + s + "' (nearest, mean, full or fit)");
}

inline const char* textureFilterName(TextureFilter f) {
    return f == TextureFilter::Mipmap ? "mipmap" : "none";
}

inline TextureFilter parseTextureFilter(const std::string& s) {
    if (s == "none") return TextureFilter::None;
    if (s == "mipmap") return TextureFilter::Mipmap;
    throw Error("--texture-filter: unknown texture filter '" + s + "' (none or mipmap)");
}

}  // namespace btf
