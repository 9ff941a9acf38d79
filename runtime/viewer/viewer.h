// The interactive viewer of btf-view (README "Commands", btf-view): a GLFW window with an
// OpenGL 4.5 core context, an orbit camera on the mouse, light direction control, and an ImGui
// panel for mode, interpolation, level of detail and component preset, with fps and frame
// times. It draws with the same renderers as the headless path (runtime/surface_renderers.h)
// into a float framebuffer, which a small display pass (shaders/viewer_display.frag) shows
// with exposure and sRGB encoding.
//
// Controls:
//   left drag            orbit the camera (phi horizontally, theta vertically)
//   wheel, right drag    camera distance (so the level of detail changes)
//   shift + left drag,   light direction (phi horizontally, theta vertically)
//   middle drag
//   ctrl + left drag     move the orbit target over the surface
//   keys                 1 / 2 / 3 relief / BTF / mixed; L false-colour LoD; H panel;
//                        R reset camera and light; P write btf-view-NNN.png in the current
//                        folder (the window as shown, without the panel); Esc / Q quit
#pragma once

#include "runtime/headless.h"
#include "runtime/render_settings.h"

#include <filesystem>
#include <string>

namespace btf {

struct ViewerOptions {
    // Initial mode, interpolation, light (unit, tangent space), lod bias or forced lod, shadows,
    // component preset, step counts and repeat; everything but the light can be changed in the
    // panel, the light with the mouse too.
    RenderSettings settings;
    // Initial camera: view (theta, phi) in radians, distance (default as btf-view --headless),
    // and the window's size in screen coordinates, width x height. rectified: start in the
    // synthesizer's rectified framing for the view (the panel switches it).
    ViewSpec view{0.0f, 0.0f, std::nullopt, 1024, 768, false};
    // Non-empty: after `frames` frames (1 if frames is 0) write the last frame's surface image
    // here (core/image.h writeImage: .exr RGBA float or .png 8-bit), exactly what
    // `btf-view --headless -o` writes for the same camera and settings (linear radiance, A =
    // coverage, no panel, no exposure or sRGB), then close the window and return.
    std::filesystem::path screenshot;
    // --environment: "sky" (the Preetham sky of these parameters, radians) or a map file,
    // already in settings.environment; the panel switches between them and none.
    std::string environment;
    float sun_theta = 0.7f, sun_phi = 0.8f, turbidity = 3.0f, env_rotation = 0.0f;
    // > 0: close the window after this many frames (tests, timing); 0: run until closed.
    int frames = 0;
    bool show_panel = true;
    bool vsync = true;
    bool debug_context = false;  // a GL debug context (synchronous GL_KHR_debug messages)
};

// Opens the window, runs until it is closed (or options.frames are drawn) and returns 0.
// Throws Error with one line: a missing or corrupt package (naming the file), "no display
// for a window (use --headless): ..." when GLFW finds no display, "OpenGL 4.5 core not
// available for a window: ...", a shader compile error (file:line), a screenshot folder that
// does not exist, or a GL error while drawing the first frame or a non-interactive run.
// Later errors in an interactive run (e.g. a setting the package cannot draw) are shown in
// the panel and the previous settings are restored.
int runViewer(const std::filesystem::path& package_path, const ViewerOptions& options);

}  // namespace btf
