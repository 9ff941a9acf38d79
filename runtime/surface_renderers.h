// The renderers of one package, owned together and chosen by mode: the relief renderer and,
// with BTF parts, the BTF / mixed renderer for a flat base; the curved renderer, in every
// mode, for a curved one (runtime/base_maps.h packageBase). Each frame is drawn into a float
// framebuffer cleared to A = 0, so A = coverage. Used by HeadlessRenderer and the viewer.
#pragma once

#include "core/base_surface.h"
#include "runtime/camera.h"
#include "runtime/render_settings.h"

#include <memory>
#include <optional>

namespace btf {

class PackageTextures;
class ReliefRenderer;
class BtfRenderer;
class CurvedRenderer;
class FloatFramebuffer;
class EnvironmentLighting;

class SurfaceRenderers {
public:
    // `base`: packageBase of the textures' package (nullopt when flat). `textures` must
    // outlive this; requires a current GL 4.5 context for its whole life. Compiles the relief
    // program (Error naming file:line) or, curved, renders the base maps.
    SurfaceRenderers(const PackageTextures& textures, const std::optional<BaseSurface>& base);
    ~SurfaceRenderers();
    SurfaceRenderers(const SurfaceRenderers&) = delete;
    SurfaceRenderers& operator=(const SurfaceRenderers&) = delete;

    // Resizes the framebuffer to the camera's image, binds and clears it (RGBA 0, depth 1),
    // and draws settings.mode with the renderer for it. Throws Error "--mode M: the package
    // has no BTF parts" for BTF / mixed modes without them, "--interp fit needs a package with
    // a fitted mean ..." for Interpolation::Fit without one, and the renderers' errors for bad
    // settings.
    const FloatFramebuffer& draw(const Camera& camera, const RenderSettings& settings);
    // The framebuffer of the last draw (nullptr before the first).
    const FloatFramebuffer* framebuffer() const { return framebuffer_.get(); }

    // The curved renderer of a curved package (its options can be changed), else nullptr.
    CurvedRenderer* curved() { return curved_.get(); }
    const std::optional<BaseSurface>& base() const { return base_; }
    // The environment of the last draw that had one (its fold time), else nullptr.
    const EnvironmentLighting* environment() const { return environment_.get(); }
    // The length the lod's distance is counted in: a curved base's tiles of the mean size
    // (BaseSurface::heightScale, curved_common.glsl curvedLod), else the unit square.
    float lodDistanceUnit() const;

private:
    const PackageTextures& textures_;
    std::optional<BaseSurface> base_;
    std::unique_ptr<ReliefRenderer> relief_;
    std::unique_ptr<BtfRenderer> btf_;
    std::unique_ptr<CurvedRenderer> curved_;
    std::unique_ptr<FloatFramebuffer> framebuffer_;
    std::unique_ptr<EnvironmentLighting> environment_;
};

}  // namespace btf
