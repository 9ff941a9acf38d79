// The windowed viewer's interactive state and its ImGui side: the control panel and the mouse
// and keyboard mapping (runtime/viewer/viewer.h lists the controls). Internal to
// runtime/viewer/viewer.cpp; kept apart so the window/GL shell and the widgets can change on
// their own.
#pragma once

#include "runtime/camera.h"
#include "runtime/render_settings.h"
#include "runtime/textures.h"

#include <string>

struct ImGuiIO;

namespace btf {

struct ViewerState {
    RenderSettings settings;      // settings.light follows light_theta / light_phi
    OrbitView orbit;              // the perspective camera (ignored while rectified)
    bool rectified = false;       // the synthesizer's rectified framing for (orbit.theta, phi)
    float light_theta = 0.0f;     // radians, [0, 90 degrees]
    float light_phi = 0.0f;       // radians, [0, 2 pi)
    float exposure_stops = 0.0f;  // display only: colour x 2^stops
    bool srgb = true;             // display only: encode as sRGB (else linear, as PNG files)
    bool show_panel = true;
    bool vsync = true;
    float render_scale = 1.0f;          // surface image size / window size (interactive runs)
    bool screenshot_requested = false;  // key P
    bool quit_requested = false;        // Esc / Q
    bool reset_requested = false;       // key R
    // The environment (runtime/environment.h): 0 none, 1 the Preetham sky, 2 the --environment
    // file; the sky's parameters (radians) and the rotation; settings.environment follows them
    // (updateEnvironment).
    int sky = 0;
    std::shared_ptr<const Environment> file_environment;
    float sun_theta = 0.7f, sun_phi = 0.8f, turbidity = 3.0f, env_rotation = 0.0f;
    bool sky_background = true;  // empty pixels show the sky (display only)
};

// Read-only facts the panel shows.
struct ViewerStats {
    const PackageTextures* textures = nullptr;
    std::string package_name;
    std::string gl_renderer;
    int width = 0, height = 0;  // the surface image's pixels
    double fps = 0.0;           // frames per second over the last half second
    double frame_ms = 0.0;      // mean wall time between frames (includes vsync waits)
    double surface_ms = -1.0;   // mean time of the surface pass to glFinish (< 0: none yet)
    float centre_lod = 0.0f;    // the level of detail at the orbit target (or the forced one)
    std::string error;          // the last drawing error, shown in red
};

// settings.light from the state's angles (unit vector; theta clamped to [0, 90] degrees, phi
// wrapped into [0, 360)).
void updateLight(ViewerState& state);

// settings.environment from the state's choice and parameters (a new sky map when the sun or
// the turbidity changed).
void updateEnvironment(ViewerState& state);

// The level of detail the renderers compute (shaders/relief_common.glsl fragmentLod) for a
// point `distance` away from a perspective eye, or anywhere in an orthographic image.
float levelOfDetail(const Camera& camera, const PackageTextures& textures,
                    const RenderSettings& settings, float distance);

// Mouse drags and the wheel (when ImGui does not want them) move the camera or the light.
void applyMouse(ViewerState& state, const ImGuiIO& io);

// A key press (GLFW key code) of the viewer's shortcuts; ignored while ImGui types text.
void applyKey(ViewerState& state, const PackageTextures& textures, int key);

// Draws the control panel (between ImGui::NewFrame and ImGui::Render).
void drawViewerPanel(ViewerState& state, const ViewerStats& stats);

}  // namespace btf
