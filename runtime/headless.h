// Headless rendering of a package (btf-view --headless, btf-check, tests, benchmarks): an EGL
// context, the package's textures and its renderers (runtime/surface_renderers.h), as one
// object; images come back as RGBA floats (row 0 = top, A = coverage: 1 where the surface
// was hit, 0 elsewhere, RGB 0 there).
//
// A curved package (its scene's "base" is a torus or a sphere, runtime/base_maps.h
// packageBase) is drawn by the curved renderer in every mode, in world space: cameras from
// makeCamera frame the whole object and RenderSettings::light is a world direction.
#pragma once

#include "core/base_surface.h"
#include "core/package.h"
#include "core/package_surface.h"  // surfacePackage: relief-only packages for btf-check
#include "core/scene.h"
#include "runtime/camera.h"
#include "runtime/render_settings.h"

#include <memory>
#include <optional>
#include <string>

namespace btf {

class GlContext;
class PackageTextures;
class SurfaceRenderers;
class CurvedRenderer;
class FloatFramebuffer;
class EnvironmentLighting;

// Where the camera is: the rectified framing of a view, or an orbit camera.
struct ViewSpec {
    float theta = 0.0f;  // view direction (toward the viewer), radians
    float phi = 0.0f;
    // Orbit camera: eye-to-centre distance in (u, v) units (world units for a curved base).
    // Default: the patch (the object's bounding sphere) fills about 80% of the image height.
    std::optional<float> distance;
    int width = 512, height = 512;
    bool rectified = false;  // rectifiedCamera for (theta, phi) instead of the orbit camera
};

// The camera for a view of a package's surface: the orbit camera looks at the centre of the
// patch (repeat x repeat tiles when tiled, else the unit square) at half the volume's depth.
// Curved base: a world-space orbit camera around the object's centre from (theta, phi)
// (world z up), `repeat` ignored; Error for view.rectified (no rectified framing exists).
Camera makeCamera(const PackageInfo& info, const ViewSpec& view, int repeat = 1);

// The orbit makeCamera uses for a non-rectified view (also the windowed viewer's start, so
// a screenshot equals the headless image of the same flags). Throws Error for a distance
// that is not finite and > 0.
OrbitView defaultOrbit(const PackageInfo& info, const ViewSpec& view, int repeat = 1);

// Per-frame wall times of `frames` frames, each ended by glFinish (ms).
struct FrameTiming {
    int frames = 0;
    double mean_ms = 0, median_ms = 0, min_ms = 0, max_ms = 0;
    double fps() const { return mean_ms > 0 ? 1000.0 / mean_ms : 0.0; }
};

class HeadlessRenderer {
public:
    // Creates the EGL context (Error "no EGL display" / "OpenGL 4.5 core not available: ..."),
    // uploads the package and compiles the relief program (Error naming file:line).
    explicit HeadlessRenderer(const Package& package, bool debug_context = false);
    ~HeadlessRenderer();
    HeadlessRenderer(const HeadlessRenderer&) = delete;
    HeadlessRenderer& operator=(const HeadlessRenderer&) = delete;

    // One frame, read back. Throws Error for BTF / mixed modes on a package without BTF parts,
    // for bad settings, and for GL errors raised while drawing.
    Image render(const Camera& camera, const RenderSettings& settings);

    // Renders `frames` frames (>= 1) and times each; the image of the last one is kept in
    // *image when given.
    FrameTiming time(const Camera& camera, const RenderSettings& settings, int frames,
                     Image* image = nullptr);

    // makeCamera and defaultOrbit for this renderer's package, without parsing its scene
    // JSON again (the base is read once, here).
    Camera camera(const ViewSpec& view, int repeat = 1) const;
    OrbitView orbit(const ViewSpec& view, int repeat = 1) const;

    const PackageTextures& textures() const { return *textures_; }
    // The curved renderer of a curved package (its options can be changed), else nullptr.
    CurvedRenderer* curved();
    GlContext& context() { return *context_; }
    // The environment of the last frame that had one (runtime/environment.h), else nullptr.
    const EnvironmentLighting* environment() const;
    double uploadSeconds() const { return upload_seconds_; }

private:
    const FloatFramebuffer& draw(const Camera& camera, const RenderSettings& settings);

    std::unique_ptr<GlContext> context_;
    std::unique_ptr<PackageTextures> textures_;
    std::unique_ptr<SurfaceRenderers> renderers_;
    double upload_seconds_ = 0;
};

}  // namespace btf
