// What a frame of the runtime renders: mode, interpolation, light, level of detail and step
// counts. Shared by the renderers, btf-view (headless and windowed) and btf-check.
#pragma once

#include "core/environment.h"
#include "core/error.h"
#include "core/modes.h"
#include "core/names.h"

#include <glm/glm.hpp>

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace btf {

struct RenderSettings {
    RenderMode mode = RenderMode::Mixed;
    Interpolation interpolation = Interpolation::Full;
    WeightFilter weight_filter = WeightFilter::Nearest;
    TextureFilter texture_filter = TextureFilter::None;
    glm::vec3 light{0.0f, 0.0f, 1.0f};  // toward the light, tangent space, unit
    float light_intensity = -1.0f;      // E0; < 0: the package's btf:light_intensity
    bool shadows = true;                // and only if the package's scene had them
    // The sky (core/environment.h, its rotation included), on the set's 81 light directions
    // (runtime/environment.h); null: none. `directional`: the light above stays on too.
    std::shared_ptr<const Environment> environment;
    bool directional = true;
    std::optional<float> lod;  // forced lod everywhere (else from the distance)
    float lod_bias = 0.0f;     // added to the distance-based lod
    bool show_lod = false;     // false-colour lod instead of radiance
    // Relief stepping (core/relief_map.h traceRelief): relaxed cone steps and halvings for
    // primary rays, cone steps for shadow rays. A ray still above the surface after
    // cone_steps counts as a miss (primary) or as lit (shadow).
    // 1024: a ray that has not met the surface after 256 steps is almost always crawling along
    // it; only those rays take the extra steps (README, btf-check: coverage at 256 and 1024).
    int cone_steps = 1024;
    int binary_steps = 16;
    int shadow_steps = 1024;
    // A tiled surface is drawn as a patch of repeat x repeat tiles (1 for non-tiled ones).
    int repeat = 1;
    // Component preset: at most this many eigen-ABRDFs per channel (Y, Cb, Cr) are summed,
    // e.g. 8/2/2 of a 16/4/4 package (thesis table 5.2); < 0: all the package has.
    std::array<int, 3> components{-1, -1, -1};
};

// The parsers of core/names.h's names, with the command-line errors for unknown ones.
inline RenderMode parseMode(const std::string& s) {
    if (const auto m = parseName<RenderMode>(s)) return *m;
    throw Error("--mode: unknown mode '" + s + "' (" + nameList<RenderMode>(" or ") + ")");
}

inline Interpolation parseInterpolation(const std::string& s) {
    if (const auto i = parseName<Interpolation>(s)) return *i;
    throw Error("--interp: unknown interpolation '" + s + "' (" + nameList<Interpolation>(" or ") +
                ")");
}

inline WeightFilter parseWeightFilter(const std::string& s) {
    if (const auto f = parseName<WeightFilter>(s)) return *f;
    throw Error("--filter: unknown filter '" + s + "' (" + nameList<WeightFilter>(" or ") + ")");
}

inline TextureFilter parseTextureFilter(const std::string& s) {
    if (const auto f = parseName<TextureFilter>(s)) return *f;
    throw Error("--texture-filter: unknown texture filter '" + s + "' (" +
                nameList<TextureFilter>(" or ") + ")");
}

}  // namespace btf
