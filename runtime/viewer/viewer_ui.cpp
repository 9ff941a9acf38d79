#include "runtime/viewer/viewer_ui.h"

#include "core/math.h"
#include "runtime/surface_pass.h"

#define GLFW_INCLUDE_NONE  // glad (textures.h) provides the GL declarations
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace btf {
namespace {

// Mouse sensitivities: radians per pixel for orbiting and the light, so a drag across a
// 1000-pixel window turns by about 300 degrees; distance factors per pixel and per wheel notch
// (a notch changes the distance by ~16%, so 4-5 notches move the lod by one level).
constexpr float kOrbitRadiansPerPixel = 0.005f;
constexpr float kLightRadiansPerPixel = 0.005f;
constexpr float kZoomPerPixel = 0.01f;
constexpr float kZoomPerNotch = 0.15f;
constexpr float kMinDistance = 1e-3f, kMaxDistance = 1e3f;
constexpr float kMaxViewTheta = 89.0f * kPi / 180.0f;  // btf-view --view's limit

float wrapAngle(float a) {
    a = std::fmod(a, 2.0f * kPi);
    return a < 0.0f ? a + 2.0f * kPi : a;
}

struct ComponentPreset {
    const char* name;
    std::array<int, 3> counts;  // < 0: all the package has
};

// Thesis table 5.2 compares 16/4/4 and 8/2/2; 0/0/0 is the mean ABRDF alone.
constexpr std::array<ComponentPreset, 6> kPresets{{{"all", {-1, -1, -1}},
                                                   {"16/4/4", {16, 4, 4}},
                                                   {"8/2/2", {8, 2, 2}},
                                                   {"4/1/1", {4, 1, 1}},
                                                   {"1/0/0", {1, 0, 0}},
                                                   {"mean only", {0, 0, 0}}}};

void modeCombo(ViewerState& s, const PackageTextures& textures) {
    const RenderMode modes[] = {RenderMode::Relief, RenderMode::Btf, RenderMode::Mixed};
    if (ImGui::BeginCombo("mode", toString(s.settings.mode))) {
        for (RenderMode m : modes) {
            // BTF and mixed need the BTF parts, relief and mixed a surface (reliefUnavailable).
            const bool usable = (m == RenderMode::Relief || textures.hasBtf()) &&
                                (m == RenderMode::Btf || textures.info().surface);
            ImGui::BeginDisabled(!usable);
            if (ImGui::Selectable(toString(m), s.settings.mode == m)) s.settings.mode = m;
            ImGui::EndDisabled();
        }
        ImGui::EndCombo();
    }
}

const char* interpolationLabel(Interpolation i) {
    switch (i) {
        case Interpolation::Nearest:
            return "nearest";
        case Interpolation::Mean:
            return "mean-only";
        case Interpolation::Full:
            return "full (9-tap)";
        case Interpolation::Fit:
            return "fitted mean";
    }
    return "full (9-tap)";
}

void interpolationCombo(ViewerState& s, const PackageTextures& textures) {
    const Interpolation all[] = {Interpolation::Nearest, Interpolation::Mean, Interpolation::Full,
                                 Interpolation::Fit};
    ImGui::BeginDisabled(s.settings.mode == RenderMode::Relief);
    if (ImGui::BeginCombo("interpolation", interpolationLabel(s.settings.interpolation))) {
        for (Interpolation i : all) {
            ImGui::BeginDisabled(i == Interpolation::Fit && !textures.hasMeanFit());
            if (ImGui::Selectable(interpolationLabel(i), s.settings.interpolation == i))
                s.settings.interpolation = i;
            ImGui::EndDisabled();
        }
        ImGui::EndCombo();
    }
    ImGui::EndDisabled();
    if (!textures.hasMeanFit() && ImGui::IsItemHovered())
        ImGui::SetTooltip("fitted mean needs a package synthesized with btf.mean = fit");
}

void componentControls(ViewerState& s, const PackageTextures& textures) {
    const std::array<int, 3>& have = textures.info().components;
    std::array<int, 3> shown = s.settings.components;
    for (int c = 0; c < 3; ++c)
        if (shown[size_t(c)] < 0) shown[size_t(c)] = have[size_t(c)];
    char current[48];
    std::snprintf(current, sizeof current, "%d/%d/%d", shown[0], shown[1], shown[2]);
    if (ImGui::BeginCombo("components", current)) {
        for (const ComponentPreset& p : kPresets) {
            char label[64];
            std::array<int, 3> n = p.counts;
            for (int c = 0; c < 3; ++c)
                n[size_t(c)] =
                    n[size_t(c)] < 0 ? have[size_t(c)] : std::min(n[size_t(c)], have[size_t(c)]);
            std::snprintf(label, sizeof label, "%s (%d/%d/%d)", p.name, n[0], n[1], n[2]);
            if (ImGui::Selectable(label, shown == n)) s.settings.components = p.counts;
        }
        ImGui::EndCombo();
    }
    int custom[3] = {shown[0], shown[1], shown[2]};
    const int most = std::max({have[0], have[1], have[2], 1});
    if (ImGui::SliderInt3("Y/Cb/Cr", custom, 0, most))
        for (int c = 0; c < 3; ++c)
            s.settings.components[size_t(c)] = std::clamp(custom[c], 0, have[size_t(c)]);
}

void lodControls(ViewerState& s, const PackageTextures& textures, float centre_lod) {
    ImGui::SliderFloat("LoD bias", &s.settings.lod_bias, -4.0f, 4.0f, "%.2f");
    bool forced = s.settings.lod.has_value();
    if (ImGui::Checkbox("force LoD", &forced))
        s.settings.lod = forced ? std::optional<float>(std::round(centre_lod)) : std::nullopt;
    if (s.settings.lod) {
        ImGui::SameLine();
        float lod = *s.settings.lod;
        const float top = float(std::max(textures.info().levels(), 1));
        ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.6f);
        if (ImGui::SliderFloat("##lod", &lod, -2.0f, top, "%.2f")) s.settings.lod = lod;
    }
    ImGui::Checkbox("false-colour LoD", &s.settings.show_lod);
    if (s.settings.show_lod)
        ImGui::TextWrapped("blue <= -1 (relief), cyan, green 0, yellow, red, magenta >= 4");
    ImGui::Text("LoD at the target: %.2f", centre_lod);
}

// The environment: none, the Preetham sky (sun, turbidity) or the --environment file, its
// rotation, the directional light and the sky behind the surface.
void environmentControls(ViewerState& s) {
    const char* names[] = {"none", "sky (Preetham)", "file"};
    bool changed = ImGui::Combo("environment", &s.sky, names, s.file_environment ? 3 : 2);
    ImGui::BeginDisabled(s.sky == 0);
    changed |= ImGui::SliderAngle("rotation", &s.env_rotation, 0.0f, 360.0f);
    ImGui::BeginDisabled(s.sky != 1);
    changed |= ImGui::SliderAngle("sun theta", &s.sun_theta, 0.0f, 90.0f);
    changed |= ImGui::SliderAngle("sun phi", &s.sun_phi, 0.0f, 360.0f);
    changed |= ImGui::SliderFloat("turbidity", &s.turbidity, kMinTurbidity, kMaxTurbidity, "%.1f");
    ImGui::EndDisabled();
    ImGui::Checkbox("directional light", &s.settings.directional);
    ImGui::Checkbox("sky background", &s.sky_background);
    ImGui::EndDisabled();
    if (s.sky == 0) s.settings.directional = true;
    if (changed) updateEnvironment(s);
}

void lightControls(ViewerState& s, const PackageTextures& textures) {
    bool changed = ImGui::SliderAngle("light theta", &s.light_theta, 0.0f, 90.0f);
    changed |= ImGui::SliderAngle("light phi", &s.light_phi, 0.0f, 360.0f);
    if (changed) updateLight(s);
    float e0 = s.settings.light_intensity < 0.0f ? textures.info().light_intensity
                                                 : s.settings.light_intensity;
    if (ImGui::SliderFloat("E0 (relief)", &e0, 0.0f, 4.0f, "%.2f")) s.settings.light_intensity = e0;
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("the BTF holds radiance at the package's E0 and is not rescaled");
    ImGui::BeginDisabled(!textures.info().shadows);
    ImGui::Checkbox("shadows", &s.settings.shadows);
    ImGui::EndDisabled();
}

void cameraControls(ViewerState& s, const PackageTextures& textures) {
    ImGui::SliderAngle("view theta", &s.orbit.theta, 0.0f, 89.0f);
    ImGui::SliderAngle("view phi", &s.orbit.phi, 0.0f, 360.0f);
    ImGui::BeginDisabled(s.rectified);
    ImGui::SliderFloat("distance", &s.orbit.distance, 0.01f, 100.0f, "%.3f",
                       ImGuiSliderFlags_Logarithmic);
    ImGui::EndDisabled();
    ImGui::Checkbox("rectified framing", &s.rectified);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("the synthesizer's orthographic image for this view (thesis eq. 3.9)");
    if (textures.info().tiled) ImGui::SliderInt("repeat", &s.settings.repeat, 1, 16);
    if (ImGui::Button("reset camera and light (R)")) s.reset_requested = true;
}

void qualityControls(ViewerState& s, const PackageTextures& textures) {
    ImGui::SliderInt("cone steps", &s.settings.cone_steps, 8, 512);
    ImGui::SliderInt("binary steps", &s.settings.binary_steps, 0, 32);
    ImGui::SliderInt("shadow steps", &s.settings.shadow_steps, 8, 512);
    ImGui::BeginDisabled(!textures.hasBtf());
    bool linear = s.settings.weight_filter == WeightFilter::Linear;
    if (ImGui::Checkbox("linear weight filter", &linear))
        s.settings.weight_filter = linear ? WeightFilter::Linear : WeightFilter::Nearest;
    ImGui::EndDisabled();
    bool mipmap = s.settings.texture_filter == TextureFilter::Mipmap;
    if (ImGui::Checkbox("mipmapped relief textures", &mipmap))
        s.settings.texture_filter = mipmap ? TextureFilter::Mipmap : TextureFilter::None;
}

}  // namespace

void updateEnvironment(ViewerState& s) {
    if (s.sky == 0) {
        s.settings.environment.reset();
    } else if (s.sky == 2 && s.file_environment) {
        s.settings.environment =
            std::make_shared<const Environment>(s.file_environment->rotated(s.env_rotation));
    } else {
        SkyParameters sky;
        sky.sun_theta = s.sun_theta;
        sky.sun_phi = s.sun_phi;
        sky.turbidity = std::clamp(s.turbidity, kMinTurbidity, kMaxTurbidity);
        s.settings.environment =
            std::make_shared<const Environment>(skyMap(sky), s.env_rotation, "sky");
    }
}

void updateLight(ViewerState& s) {
    s.light_theta = std::clamp(s.light_theta, 0.0f, 0.5f * kPi);
    s.light_phi = wrapAngle(s.light_phi);
    s.settings.light = sphericalDirection(s.light_theta, s.light_phi);
}

float levelOfDetail(const Camera& camera, const PackageTextures& textures,
                    const RenderSettings& settings, float distance) {
    // The renderers' own lod parameters (runtime/surface_pass.cpp), evaluated as
    // relief_common.glsl fragmentLod does.
    const FrameUniforms f = frameUniforms(textures, camera, settings);
    if (f.models.z & kFlagForcedLod) return f.lod_params.w;
    // max(): as the shader, a zero footprint has no finite logarithm
    return std::log2(std::max(distance * f.lod_params.x + f.lod_params.y, 1e-20f)) + f.lod_params.z;
}

void applyMouse(ViewerState& s, const ImGuiIO& io) {
    if (io.WantCaptureMouse) return;
    const float dx = io.MouseDelta.x, dy = io.MouseDelta.y;
    // ImGui reports -FLT_MAX deltas while the mouse is outside the window
    const bool moved = std::isfinite(dx) && std::isfinite(dy) && std::abs(dx) < 1e6f &&
                       std::abs(dy) < 1e6f && (dx != 0.0f || dy != 0.0f);
    // A button counts as dragging from the frame after its press, so a move that arrives in
    // the same frame as the press (a slow frame) does not jump the camera.
    const bool left = io.MouseDown[0] && !io.MouseClicked[0];
    const bool right = io.MouseDown[1] && !io.MouseClicked[1];
    const bool middle = io.MouseDown[2] && !io.MouseClicked[2];
    const bool light_drag = (left && io.KeyShift) || middle;
    if (moved && light_drag) {
        s.light_phi += dx * kLightRadiansPerPixel;
        s.light_theta += dy * kLightRadiansPerPixel;
        updateLight(s);
    } else if (moved && left && io.KeyCtrl && !s.rectified) {
        // Pan in the base plane along the screen's axes (camera.h: at phi = 0 screen right is
        // +v and screen up -u); one pixel moves by the footprint at the target.
        const glm::vec2 screen_right(-std::sin(s.orbit.phi), std::cos(s.orbit.phi));
        const glm::vec2 screen_up(-std::cos(s.orbit.phi), -std::sin(s.orbit.phi));
        const float height = std::max(io.DisplaySize.y, 1.0f);
        const float scale = s.orbit.distance * 2.0f * std::tan(0.5f * s.orbit.fovy) / height;
        glm::vec2 t(s.orbit.target.x, s.orbit.target.y);
        t += scale * (-dx * screen_right + dy * screen_up);
        // keep the target over (or next to) the patch so the surface cannot get lost
        const float side = float(std::max(s.settings.repeat, 1));
        s.orbit.target.x = std::clamp(t.x, -0.5f, side + 0.5f);
        s.orbit.target.y = std::clamp(t.y, -0.5f, side + 0.5f);
    } else if (moved && left) {
        s.orbit.phi = wrapAngle(s.orbit.phi - dx * kOrbitRadiansPerPixel);
        s.orbit.theta = std::clamp(s.orbit.theta - dy * kOrbitRadiansPerPixel, 0.0f, kMaxViewTheta);
    } else if (moved && right) {
        s.orbit.distance *= std::exp(dy * kZoomPerPixel);
    }
    if (io.MouseWheel != 0.0f && std::isfinite(io.MouseWheel))
        s.orbit.distance *= std::exp(-io.MouseWheel * kZoomPerNotch);
    s.orbit.distance = std::clamp(s.orbit.distance, kMinDistance, kMaxDistance);
}

void applyKey(ViewerState& s, const PackageTextures& textures, int key) {
    switch (key) {
        case GLFW_KEY_1:
            if (textures.info().surface) s.settings.mode = RenderMode::Relief;
            break;
        case GLFW_KEY_2:
            if (textures.hasBtf()) s.settings.mode = RenderMode::Btf;
            break;
        case GLFW_KEY_3:
            if (textures.hasBtf() && textures.info().surface) s.settings.mode = RenderMode::Mixed;
            break;
        case GLFW_KEY_L:
            s.settings.show_lod = !s.settings.show_lod;
            break;
        case GLFW_KEY_H:
            s.show_panel = !s.show_panel;
            break;
        case GLFW_KEY_R:
            s.reset_requested = true;
            break;
        case GLFW_KEY_P:
            s.screenshot_requested = true;
            break;
        case GLFW_KEY_ESCAPE:
        case GLFW_KEY_Q:
            s.quit_requested = true;
            break;
        default:
            break;
    }
}

void drawViewerPanel(ViewerState& s, const ViewerStats& stats) {
    if (!s.show_panel || !stats.textures) return;
    const PackageTextures& textures = *stats.textures;
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(340, 0), ImGuiCond_FirstUseEver);
    if (!ImGui::Begin("btf-view")) {
        ImGui::End();
        return;
    }
    ImGui::Text("%.1f fps  %.2f ms/frame", stats.fps, stats.frame_ms);
    if (stats.surface_ms >= 0.0)
        ImGui::Text("surface pass %.2f ms at %dx%d", stats.surface_ms, stats.width, stats.height);
    if (!stats.error.empty())
        ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "%s", stats.error.c_str());

    modeCombo(s, textures);
    interpolationCombo(s, textures);
    ImGui::BeginDisabled(!textures.hasBtf());
    componentControls(s, textures);
    ImGui::EndDisabled();
    lodControls(s, textures, stats.centre_lod);

    if (ImGui::CollapsingHeader("light", ImGuiTreeNodeFlags_DefaultOpen))
        lightControls(s, textures);
    if (ImGui::CollapsingHeader("environment", ImGuiTreeNodeFlags_DefaultOpen))
        environmentControls(s);
    if (ImGui::CollapsingHeader("camera")) cameraControls(s, textures);
    if (ImGui::CollapsingHeader("quality")) qualityControls(s, textures);
    if (ImGui::CollapsingHeader("display")) {
        ImGui::SliderFloat("exposure", &s.exposure_stops, -6.0f, 6.0f, "%+.1f stops");
        ImGui::Checkbox("sRGB", &s.srgb);
        ImGui::Checkbox("vsync", &s.vsync);
        // Fewer pixels keep a software rasterizer (llvmpipe) interactive.
        const float scales[] = {1.0f, 0.5f, 0.25f};
        const char* names[] = {"1", "1/2", "1/4"};
        int current = s.render_scale >= 0.75f ? 0 : s.render_scale >= 0.375f ? 1 : 2;
        if (ImGui::Combo("render scale", &current, names, 3)) s.render_scale = scales[current];
    }
    if (ImGui::CollapsingHeader("package")) {
        const PackageInfo& info = textures.info();
        ImGui::TextWrapped("%s", stats.package_name.c_str());
        ImGui::Text("R %d, %d levels, components %d/%d/%d, mean %s", info.resolution, info.levels(),
                    info.components[0], info.components[1], info.components[2],
                    toString(info.mean));
        ImGui::Text("depth %.3f, %s, %s + %s", info.depth, info.tiled ? "tiled" : "block",
                    toString(info.diffuse_model), toString(info.specular_model));
        ImGui::Text("GPU memory %.2f MB", double(textures.totalBytes()) / 1e6);
        ImGui::TextWrapped("%s", stats.gl_renderer.c_str());
    }
    ImGui::End();
}

}  // namespace btf
