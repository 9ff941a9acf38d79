// The windowed viewer's shell: the frame loop, the display pass and screenshots. The surface
// is drawn by the headless path's renderers (runtime/surface_renderers.h) into a float
// framebuffer; the window lives in window.cpp, the widgets and the mouse mapping in
// viewer_ui.cpp.
#include "runtime/viewer/viewer.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image.h"
#include "core/limits.h"
#include "core/log.h"
#include "core/math.h"
#include "core/package.h"
#include "core/package_surface.h"
#include "runtime/base_maps.h"
#include "runtime/environment.h"
#include "runtime/gl_context.h"
#include "runtime/gl_program.h"
#include "runtime/surface_renderers.h"
#include "runtime/textures.h"
#include "runtime/viewer/viewer_ui.h"
#include "runtime/viewer/window.h"

// glad's GL header before GLFW's, and GLFW told not to include a GL header of its own
#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace btf {
namespace {

namespace fs = std::filesystem;

// The display image's texture unit: past the package's units, so nothing is unbound.
constexpr int kDisplayUnit = kUnitCount;
constexpr int kSkyUnit = kUnitCount + 1;  // the environment map behind the surface
static_assert(kSkyUnit < kUnitFolded, "below the environment fold's units");
// Display value of pixels without surface: a neutral mid grey that neither black nor white
// surfaces vanish against.
constexpr float kBackground[3] = {0.22f, 0.23f, 0.25f};

// The display pass: the float image to the window (shaders/viewer_display.frag).
class DisplayPass {
public:
    DisplayPass()
        : program_(GlProgram::graphics("relief.vert", "viewer_display.frag",
                                       {"DISPLAY_UNIT " + std::to_string(kDisplayUnit),
                                        "SKY_UNIT " + std::to_string(kSkyUnit)})) {
        glCreateVertexArrays(1, &vao_);
        exposure_ = program_.uniformLocation("exposure");
        srgb_ = program_.uniformLocation("encode_srgb");
        background_ = program_.uniformLocation("background");
        scale_ = program_.uniformLocation("scale");
        sky_on_ = program_.uniformLocation("sky_on");
        sky_inv_view_proj_ = program_.uniformLocation("sky_inv_view_proj");
        sky_rotation_ = program_.uniformLocation("sky_rotation");
        window_size_ = program_.uniformLocation("window_size");
    }
    ~DisplayPass() {
        glDeleteTextures(1, &sky_texture_);
        glDeleteVertexArrays(1, &vao_);
    }
    DisplayPass(const DisplayPass&) = delete;
    DisplayPass& operator=(const DisplayPass&) = delete;

    // Fills the window's width x height pixels; `image` may be smaller (render scale).
    // `sky`: drawn where no surface is, seen from `camera` (null: the grey background).
    void draw(const FloatFramebuffer& image, int width, int height, float exposure_stops, bool srgb,
              const std::shared_ptr<const Environment>& sky, const Camera& camera) {
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glViewport(0, 0, width, height);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_BLEND);
        program_.use();
        glUniform1f(exposure_, std::exp2(exposure_stops));
        glUniform1i(srgb_, srgb ? 1 : 0);
        glUniform3fv(background_, 1, kBackground);
        glUniform2f(scale_, float(image.width()) / float(std::max(width, 1)),
                    float(image.height()) / float(std::max(height, 1)));
        glBindTextureUnit(kDisplayUnit, image.colorTexture());
        glUniform1i(sky_on_, sky ? 1 : 0);
        glUniform2f(window_size_, float(width), float(height));
        if (sky) {
            uploadSky(sky);
            glUniformMatrix4fv(sky_inv_view_proj_, 1, GL_FALSE, &camera.inv_view_proj[0][0]);
            glUniform1f(sky_rotation_, sky->rotation());
            glBindTextureUnit(kSkyUnit, sky_texture_);
        }
        glBindVertexArray(vao_);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindVertexArray(0);
    }

private:
    // The map as an RGB float texture, again when it is another map (rotations share one).
    void uploadSky(const std::shared_ptr<const Environment>& sky) {
        if (sky_ == sky) return;
        const Image& map = sky->map();
        const bool same_map = sky_ && sky_->map().width == map.width &&
                              sky_->map().height == map.height && sky_->map().data == map.data;
        sky_ = sky;  // held, so no later map can reuse its address
        if (same_map) return;
        glDeleteTextures(1, &sky_texture_);
        glCreateTextures(GL_TEXTURE_2D, 1, &sky_texture_);
        glTextureStorage2D(sky_texture_, 1, GL_RGB32F, map.width, map.height);
        glTextureSubImage2D(sky_texture_, 0, 0, 0, map.width, map.height, GL_RGB, GL_FLOAT,
                            map.data.data());
    }

    GlProgram program_;
    GLuint vao_ = 0;
    GLint exposure_ = -1, srgb_ = -1, background_ = -1, scale_ = -1;
    GLint sky_on_ = -1, sky_inv_view_proj_ = -1, sky_rotation_ = -1, window_size_ = -1;
    GLuint sky_texture_ = 0;
    std::shared_ptr<const Environment> sky_;
};

// Frames per second and mean frame time over windows of about half a second.
class FrameClock {
public:
    // Call once per frame; true when new figures are ready.
    bool tick() {
        ++frames_;
        const double t = window_.seconds();
        if (t < 0.5) return false;
        fps_ = double(frames_) / t;
        frame_ms_ = 1000.0 * t / double(frames_);
        frames_ = 0;
        window_.reset();
        return true;
    }
    double fps() const { return fps_; }
    double frameMs() const { return frame_ms_; }

private:
    Timer window_;
    int frames_ = 0;
    double fps_ = 0.0, frame_ms_ = 0.0;
};

ViewerState initialState(const ViewerOptions& options, const PackageTextures& textures) {
    ViewerState s;
    s.settings = options.settings;
    if (s.settings.mode != RenderMode::Relief && !textures.hasBtf()) {
        logInfo(std::string("btf-view: the package has no BTF parts; relief mode instead of ") +
                toString(s.settings.mode));
        s.settings.mode = RenderMode::Relief;
    }
    s.settings.mode = surfaceRenderMode(textures.info(), s.settings.mode);
    if (!textures.info().tiled) s.settings.repeat = 1;
    // btf-view --headless's orbit for the view, so a screenshot matches its image
    s.orbit = defaultOrbit(textures.info(), options.view, s.settings.repeat);
    s.rectified = options.view.rectified;
    const float length = glm::length(s.settings.light);
    if (!std::isfinite(length) || std::abs(length - 1.0f) > 1e-3f)
        throw Error("viewer: the light direction must be a unit vector");
    sphericalAngles(s.settings.light, s.light_theta, s.light_phi);
    if (s.light_theta > 0.5f * kPi) throw Error("--light: theta must be in [0, 90] degrees");
    // keep the caller's exact vector: updateLight() would round it through the angles
    s.show_panel = options.show_panel;
    s.vsync = options.vsync;
    s.sky = options.environment.empty() ? 0 : options.environment == "sky" ? 1 : 2;
    if (s.sky == 2) s.file_environment = options.settings.environment;
    s.sun_theta = options.sun_theta;
    s.sun_phi = options.sun_phi;
    s.turbidity = options.turbidity;
    s.env_rotation = options.env_rotation;
    return s;
}

Camera viewerCamera(const ViewerState& s, const PackageInfo& info, int width, int height) {
    if (s.rectified) {
        ViewSpec view;
        view.theta = s.orbit.theta;
        view.phi = s.orbit.phi;
        view.width = width;
        view.height = height;
        view.rectified = true;
        return makeCamera(info, view, s.settings.repeat);
    }
    return orbitCamera(s.orbit, width, height);
}

Image readSurfaceImage(const FloatFramebuffer& framebuffer) {
    Image image(framebuffer.width(), framebuffer.height(), 4);
    image.data = framebuffer.readRgba();
    return image;
}

// The window's back buffer as shown (exposure, sRGB, background), row 0 at the top: RGB in
// [0, 1]. Read after the display pass and before the panel is drawn over it.
Image readDisplayImage(int width, int height) {
    std::vector<float> bottom_up(size_t(width) * size_t(height) * 3);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGB, GL_FLOAT, bottom_up.data());
    Image image(width, height, 3);
    const size_t row = size_t(width) * 3;
    for (int y = 0; y < height; ++y)
        std::copy_n(&bottom_up[size_t(height - 1 - y) * row], row, &image.data[size_t(y) * row]);
    return image;
}

// btf-view-000.png, -001, ... : the first name not taken in the current folder.
fs::path nextScreenshotName() {
    for (int n = 0; n < 1000; ++n) {
        char name[32];
        std::snprintf(name, sizeof name, "btf-view-%03d.png", n);
        if (!fs::exists(name)) return name;
    }
    throw Error("screenshot: btf-view-000.png .. btf-view-999.png all exist");
}

struct KeyTarget {
    ViewerState* state = nullptr;
    const PackageTextures* textures = nullptr;
};

void onKey(GLFWwindow* window, int key, int, int action, int) {
    auto* target = static_cast<KeyTarget*>(glfwGetWindowUserPointer(window));
    if (!target || !target->state || action != GLFW_PRESS) return;
    if (ImGui::GetCurrentContext() && ImGui::GetIO().WantTextInput) return;
    applyKey(*target->state, *target->textures, key);
}

void validate(const ViewerOptions& options) {
    if (options.frames < 0) throw Error("--frames must be >= 0");
    // Before a window opens (makeCamera checks the same range for every frame).
    if (!kImageSide.admits(options.view.width) || !kImageSide.admits(options.view.height))
        throw Error("window size " + std::to_string(options.view.width) + "x" +
                    std::to_string(options.view.height) + " outside 1x1 .. " +
                    std::to_string(kImageSide.max) + "x" + std::to_string(kImageSide.max));
    if (!options.screenshot.empty()) requireOutputFolder(options.screenshot, "--screenshot");
}

// Surface-pass times (ms): the mean over the clock's window for the panel, the sum over the
// run for the closing line.
struct SurfaceTimes {
    double window_sum = 0.0, total = 0.0;
    int window_count = 0;
    void add(double ms) {
        window_sum += ms;
        total += ms;
        ++window_count;
    }
    double takeWindowMean() {
        const double mean = window_count > 0 ? window_sum / window_count : -1.0;
        window_sum = 0.0;
        window_count = 0;
        return mean;
    }
};

// One run of the window: the frame loop over the package's renderers. A scripted run (frames
// or a screenshot) draws at the window's size and reports any error; an interactive one
// shows later errors in the panel and goes back to the last settings that drew.
class ViewerLoop {
public:
    ViewerLoop(WindowContext& window, const PackageTextures& textures, SurfaceRenderers& renderers,
               ViewerState& state, const ViewerOptions& options, ViewerStats stats)
        : window_(window),
          textures_(textures),
          renderers_(renderers),
          state_(state),
          options_(options),
          stats_(std::move(stats)),
          interactive_(options.frames == 0 && options.screenshot.empty()),
          frame_limit_(interactive_ ? 0 : std::max(options.frames, 1)),
          initial_(state),
          last_good_(state.settings),
          vsync_(state.vsync) {
        glfwSwapInterval(vsync_ ? 1 : 0);
    }

    void run() {
        Timer run_timer;
        while (!glfwWindowShouldClose(window_.get()) && !state_.quit_requested)
            if (!frame()) break;
        if (!interactive_) logClosingLine(run_timer.seconds());
    }

private:
    // Events, surface, display, panel, swap; false after a scripted run's last frame.
    bool frame() {
        glfwPollEvents();
        int width = 0, height = 0;
        glfwGetFramebufferSize(window_.get(), &width, &height);
        if (width <= 0 || height <= 0) {  // minimized: nothing to draw, wait for events
            glfwWaitEvents();
            return true;
        }
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        applyMouse(state_, ImGui::GetIO());
        if (state_.reset_requested) reset();
        drawSurface(width, height);
        const FloatFramebuffer& surface = *renderers_.framebuffer();
        const bool sky = state_.sky_background && state_.settings.environment;
        display_.draw(surface, width, height, state_.exposure_stops, state_.srgb,
                      sky ? state_.settings.environment : nullptr, camera_);
        if (state_.screenshot_requested) writeKeyScreenshot(width, height);
        drawViewerPanel(state_, stats_);
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        ++frames_;

        const bool last_frame = frame_limit_ > 0 && frames_ >= frame_limit_;
        if (last_frame && !options_.screenshot.empty())
            writeRadianceImage(options_.screenshot, readSurfaceImage(surface));
        glfwSwapBuffers(window_.get());
        if (!interactive_) {
            glFinish();  // so the frame count and times are of finished frames
            window_.checkErrors("drawing");
        }
        updateFigures();
        return !last_frame;
    }

    // Key R: camera and light as at the start.
    void reset() {
        state_.orbit = initial_.orbit;
        state_.light_theta = initial_.light_theta;
        state_.light_phi = initial_.light_phi;
        state_.settings.light = initial_.settings.light;
        state_.reset_requested = false;
    }

    // The surface at the render scale, as HeadlessRenderer draws it (cleared to A = 0, one
    // pass), timed for the panel.
    void drawSurface(int width, int height) {
        const float scale = interactive_ ? state_.render_scale : 1.0f;
        stats_.width = std::max(1, int(std::lround(float(width) * scale)));
        stats_.height = std::max(1, int(std::lround(float(height) * scale)));
        if (renderers_.curved()) state_.rectified = false;  // the panel's switch: no framing
        const Camera camera = viewerCamera(state_, textures_.info(), stats_.width, stats_.height);
        camera_ = camera;
        try {
            stats_.centre_lod = levelOfDetail(camera, textures_, state_.settings,
                                              state_.orbit.distance / renderers_.lodDistanceUnit());
            // Wall time up to glFinish, as HeadlessRenderer::time, so the panel shows the figure
            // btf-view --headless --frames reports; a GPU timer query would not do on
            // llvmpipe, which renders at the flush rather than inside the query.
            glFinish();
            Timer timer;
            renderers_.draw(camera, state_.settings);
            glFinish();
            times_.add(1000.0 * timer.seconds());
            window_.checkErrors("drawing");
            last_good_ = state_.settings;
        } catch (const Error& e) {
            // The first frame and a scripted run have nothing better to show: report it.
            if (!interactive_ || frames_ == 0) throw;
            logInfo(std::string("btf-view: ") + e.what());
            stats_.error = e.what();
            state_.settings = last_good_;
            window_.takeErrors();
        }
    }

    // Key P: what the window shows, without the panel.
    void writeKeyScreenshot(int width, int height) {
        state_.screenshot_requested = false;
        try {
            const fs::path name = nextScreenshotName();
            writeImage(name, readDisplayImage(width, height));
            logInfo("btf-view: wrote " + name.string());
        } catch (const Error& e) {  // e.g. a read-only folder: say so, keep running
            logInfo(std::string("btf-view: ") + e.what());
            stats_.error = e.what();
        }
    }

    // fps and frame times for the panel; the swap interval when the panel changed it.
    void updateFigures() {
        if (clock_.tick()) {
            stats_.fps = clock_.fps();
            stats_.frame_ms = clock_.frameMs();
            if (const double mean = times_.takeWindowMean(); mean >= 0.0) stats_.surface_ms = mean;
        }
        if (state_.vsync != vsync_) {
            vsync_ = state_.vsync;
            glfwSwapInterval(vsync_ ? 1 : 0);
        }
    }

    void logClosingLine(double seconds) const {
        const double n = double(std::max(frames_, 1));
        char line[160];
        std::snprintf(line, sizeof line,
                      "btf-view: %d frames in a %dx%d window, %.2f ms/frame, surface pass %.2f ms",
                      frames_, stats_.width, stats_.height, 1000.0 * seconds / n, times_.total / n);
        logInfo(line);
    }

    WindowContext& window_;
    const PackageTextures& textures_;
    SurfaceRenderers& renderers_;
    ViewerState& state_;
    const ViewerOptions& options_;
    ViewerStats stats_;
    const bool interactive_;
    const int frame_limit_;
    const ViewerState initial_;
    RenderSettings last_good_;
    bool vsync_;
    DisplayPass display_;
    Camera camera_;  // of the last surface drawn, for the sky behind it
    FrameClock clock_;
    SurfaceTimes times_;
    int frames_ = 0;
};

}  // namespace

int runViewer(const fs::path& package_path, const ViewerOptions& options) {
    validate(options);
    // The package first: a missing or corrupt file is the error to report even without a
    // display.
    const Package package = readPackage(package_path, PackageParts::All, PackageForm::Stored);

    WindowContext window(options.view.width, options.view.height,
                         "btf-view - " + package_path.filename().string(), options.debug_context);
    ViewerStats stats;
    stats.package_name = package_path.string();
    stats.gl_renderer = window.renderer();
    logVerbose("btf-view: " + stats.gl_renderer + ", OpenGL " +
               reinterpret_cast<const char*>(glGetString(GL_VERSION)) + " (GLFW window)");

    ViewerState state;
    KeyTarget key_target;
    glfwSetWindowUserPointer(window.get(), &key_target);
    glfwSetKeyCallback(window.get(), &onKey);  // before ImGui, which chains it
    ImGuiSession imgui(window.get());

    // GL objects, destroyed (in reverse order) while the context still exists.
    PackageTextures textures(package);
    SurfaceRenderers renderers(textures, packageBase(package.info));
    window.checkErrors("uploading the package");
    logVerbose(textureTable(textures.textures()));

    state = initialState(options, textures);
    if (renderers.curved() && state.rectified)
        throw Error("--rectified: a curved base has no rectified framing (use --view)");
    key_target = {&state, &textures};
    stats.textures = &textures;
    ViewerLoop(window, textures, renderers, state, options, stats).run();
    key_target = {};
    return 0;
}

}  // namespace btf
