// The environment light on the GPU (README, "btf-view": --environment): the sky discretized
// onto the 81 light directions (core/environment.h directionIrradiance, E_i) for the relief
// renderer, and the BTF folded with it for the BTF renderer (shaders/env_fold.comp): per view,
// level and component the three RGB scalars sum_i (E_i / E0) e_kj(v, l_i), and per view the
// folded mean. Refolded only when the environment or its rotation changes; per pixel the BTF
// then costs one pass over the weights (shaders/btf_environment.glsl), not 81 lights.
#pragma once

#include "core/environment.h"
#include "core/shared_glsl.h"
#include "runtime/camera.h"
#include "runtime/gl_program.h"
#include "runtime/textures.h"

#include <glad/gl.h>
#include <glm/glm.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace btf {

// Texture units of the folded maps (after the package's, runtime/textures.h; GL 4.5 gives a
// fragment shader at least 16).
inline constexpr int kUnitFolded = 14;
inline constexpr int kUnitFoldedMean = 15;
static_assert(kUnitCount <= kUnitFolded, "the folded maps' units follow the package's");

using glsl::kEnvironmentBlockBinding;

// Uniform block `EnvironmentLight` of shaders/environment_block.glsl, std140.
struct alignas(16) EnvironmentUniforms {
    glm::vec4 irradiance[kDirectionCount];  // xyz E_i
    glm::vec4 direction[kDirectionCount];   // xyz direction i
    glm::vec4 total;                        // xyz sum_i E_i / E0, w directional light on
    glm::vec4 scale;                        // x 1 / E0
};
static_assert(sizeof(EnvironmentUniforms) == (2 * kDirectionCount + 2) * 16,
              "std140 layout of the EnvironmentLight block");

// The defines a surface program needs to light with the environment: ENVIRONMENT and the
// folded maps' texture units.
std::vector<std::string> environmentDefines();

// btf-view's --environment FILE|sky: a lat-long map file (core/environment.h makeEnvironment)
// or the Preetham sky with sun (theta, phi) and turbidity (degrees), turned by `rotation`
// degrees. Throws Error with one line naming the flag.
std::shared_ptr<const Environment> viewEnvironment(const std::string& spec, float sun_theta,
                                                   float sun_phi, float turbidity, float rotation);

// Fills the pixels of `image` (RGBA, row 0 at the top) that the surface left empty (A = 0)
// with the sky seen through them from `camera`: the radiance arriving along each pixel
// centre's ray (black below the horizon, the ground), with A = 1: the image becomes a
// picture, its coverage is lost.
void drawBackground(Image& image, const Camera& camera, const Environment& environment);

class EnvironmentLighting {
public:
    // Creates the block and, for a package with BTF parts, the folded maps and the fold
    // programs. Requires a current GL 4.5 context for its whole life; `textures` outlives it.
    explicit EnvironmentLighting(const PackageTextures& textures);
    ~EnvironmentLighting();
    EnvironmentLighting(const EnvironmentLighting&) = delete;
    EnvironmentLighting& operator=(const EnvironmentLighting&) = delete;

    // Folds `environment` unless it is the one folded last (same object and rotation).
    // Throws Error for a BTF package synthesized at E0 = 0 (its BTF holds the ambient only).
    void update(const std::shared_ptr<const Environment>& environment);
    // Binds the block (with the directional light on or off) and the folded maps.
    void bind(bool directional);

    // Seconds the last fold took: E_i on the CPU, the fold on the GPU up to glFinish.
    double foldSeconds() const { return fold_seconds_; }
    const DirectionIrradiance& irradiance() const { return irradiance_; }
    size_t foldedBytes() const;

private:
    void fold();

    const PackageTextures& textures_;
    EnvironmentUniforms uniforms_{};
    GLuint block_ = 0;
    GLuint folded_ = 0, folded_mean_ = 0;
    int folded_width_ = 0, folded_height_ = 0;
    std::optional<GlProgram> fold_levels_, fold_mean_;
    std::shared_ptr<const Environment> current_;
    float current_rotation_ = 0.0f;
    DirectionIrradiance irradiance_{};
    double fold_seconds_ = 0.0;
};

}  // namespace btf
