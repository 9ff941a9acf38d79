// The windowed viewer's shell: GLFW window and context, the frame loop, the display pass and
// screenshots. The surface is drawn by the headless path's renderers into a float framebuffer;
// the widgets and the mouse mapping live in runtime/viewer_ui.cpp.
#include "runtime/viewer.h"

#include "core/error.h"
#include "core/image.h"
#include "core/log.h"
#include "core/math.h"
#include "core/package.h"
#include "runtime/base_maps.h"
#include "runtime/btf_renderer.h"
#include "runtime/curved_renderer.h"
#include "runtime/gl_context.h"
#include "runtime/gl_program.h"
#include "runtime/relief_renderer.h"
#include "runtime/textures.h"
#include "runtime/viewer_ui.h"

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
#include <memory>
#include <string>
#include <vector>

namespace btf {
namespace {

namespace fs = std::filesystem;

// The display image's texture unit: past the package's units, so nothing is unbound.
constexpr int kDisplayUnit = kUnitCount;
// Display value of pixels without surface: a neutral mid grey that neither black nor white
// surfaces vanish against.
constexpr float kBackground[3] = {0.22f, 0.23f, 0.25f};

// GLFW reports errors through a callback; the last one is kept for the error message.
struct GlfwError {
    int code = 0;
    std::string text;
};
GlfwError& lastGlfwError() {
    static GlfwError e;
    return e;
}
void onGlfwError(int code, const char* description) {
    lastGlfwError() = {code, description ? description : "unknown GLFW error"};
}

class GlfwSession {
public:
    GlfwSession() {
        glfwSetErrorCallback(&onGlfwError);
        if (!glfwInit())
            throw Error("no display for a window (use --headless): " + lastGlfwError().text);
    }
    ~GlfwSession() { glfwTerminate(); }
    GlfwSession(const GlfwSession&) = delete;
    GlfwSession& operator=(const GlfwSession&) = delete;
};

class Window {
public:
    Window(int width, int height, const std::string& title, bool debug) {
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, debug ? GLFW_TRUE : GLFW_FALSE);
        // the renderers write depth into their own framebuffer; the window needs none
        glfwWindowHint(GLFW_DEPTH_BITS, 0);
        lastGlfwError() = {};
        window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
        if (!window_) {
            const GlfwError& e = lastGlfwError();
            if (e.code == GLFW_VERSION_UNAVAILABLE || e.code == GLFW_API_UNAVAILABLE)
                throw Error("OpenGL 4.5 core not available for a window: " + e.text);
            throw Error("cannot open an OpenGL 4.5 core window: " +
                        (e.text.empty() ? std::string("unknown GLFW error") : e.text));
        }
        glfwMakeContextCurrent(window_);
        const int version = gladLoadGL(glfwGetProcAddress);
        if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 45) {
            glfwDestroyWindow(window_);
            throw Error("OpenGL 4.5 core not available for a window: got " +
                        std::to_string(GLAD_VERSION_MAJOR(version)) + "." +
                        std::to_string(GLAD_VERSION_MINOR(version)));
        }
    }
    ~Window() { glfwDestroyWindow(window_); }
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;
    GLFWwindow* get() const { return window_; }

private:
    GLFWwindow* window_ = nullptr;
};

// GL_KHR_debug (core since 4.3): errors are collected for the frame loop, the rest logged
// verbosely. Registered for this object's life, which must lie within the context's.
struct DebugMessages {
    std::vector<std::string> errors;

    explicit DebugMessages(bool synchronous) {
        glEnable(GL_DEBUG_OUTPUT);
        if (synchronous) glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
        glDebugMessageCallback(&DebugMessages::callback, this);
    }
    ~DebugMessages() { glDebugMessageCallback(nullptr, nullptr); }
    DebugMessages(const DebugMessages&) = delete;
    DebugMessages& operator=(const DebugMessages&) = delete;

    static void GLAPIENTRY callback(GLenum, GLenum type, GLuint, GLenum severity, GLsizei length,
                                    const GLchar* message, const void* user) {
        auto* self = static_cast<DebugMessages*>(const_cast<void*>(user));
        const std::string text(
            message, length > 0 ? size_t(length) : std::char_traits<char>::length(message));
        if (type == GL_DEBUG_TYPE_ERROR || severity == GL_DEBUG_SEVERITY_HIGH) {
            if (self->errors.size() < 16) self->errors.push_back(text);
        } else if (severity != GL_DEBUG_SEVERITY_NOTIFICATION) {
            logVerbose("GL: " + text);
        }
    }

    // Driver messages and glGetError codes since the last call, as one line, or "".
    std::string take() {
        for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError()) {
            char code[32];
            std::snprintf(code, sizeof code, "glGetError 0x%04x", unsigned(e));
            errors.push_back(code);
        }
        std::string line;
        if (!errors.empty()) line = errors.front();
        if (errors.size() > 1) line += " (+" + std::to_string(errors.size() - 1) + " more)";
        errors.clear();
        return line;
    }
};

class ImGuiSession {
public:
    explicit ImGuiSession(GLFWwindow* window) {
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the user's folder
        ImGui::StyleColorsDark();
        // true: ImGui installs its GLFW callbacks and chains the viewer's key callback
        if (!ImGui_ImplGlfw_InitForOpenGL(window, true) ||
            !ImGui_ImplOpenGL3_Init("#version 450 core")) {
            ImGui::DestroyContext();
            throw Error("cannot initialize the ImGui panel");
        }
    }
    ~ImGuiSession() {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
    ImGuiSession(const ImGuiSession&) = delete;
    ImGuiSession& operator=(const ImGuiSession&) = delete;
};

// The display pass: the float image to the window (shaders/viewer_display.frag).
class DisplayPass {
public:
    DisplayPass()
        : program_(GlProgram::graphics("relief.vert", "viewer_display.frag",
                                       {"DISPLAY_UNIT " + std::to_string(kDisplayUnit)})) {
        glCreateVertexArrays(1, &vao_);
        exposure_ = program_.uniformLocation("exposure");
        srgb_ = program_.uniformLocation("encode_srgb");
        background_ = program_.uniformLocation("background");
        scale_ = program_.uniformLocation("scale");
    }
    ~DisplayPass() { glDeleteVertexArrays(1, &vao_); }
    DisplayPass(const DisplayPass&) = delete;
    DisplayPass& operator=(const DisplayPass&) = delete;

    // Fills the window's width x height pixels; `image` may be smaller (render scale).
    void draw(const FloatFramebuffer& image, int width, int height, float exposure_stops,
              bool srgb) {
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
        glBindVertexArray(vao_);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindVertexArray(0);
    }

private:
    GlProgram program_;
    GLuint vao_ = 0;
    GLint exposure_ = -1, srgb_ = -1, background_ = -1, scale_ = -1;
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

// The orbit camera btf-view --headless uses for `view` (runtime/headless.cpp makeCamera), so
// a screenshot matches the headless image of the same flags.
OrbitView initialOrbit(const PackageInfo& info, const ViewSpec& view, int repeat) {
    return defaultOrbit(info, view, repeat);
}

ViewerState initialState(const ViewerOptions& options, const PackageTextures& textures) {
    ViewerState s;
    s.settings = options.settings;
    if (s.settings.mode != RenderMode::Relief && !textures.hasBtf()) {
        logInfo(std::string("btf-view: the package has no BTF parts; relief mode instead of ") +
                modeName(s.settings.mode));
        s.settings.mode = RenderMode::Relief;
    }
    if (!textures.info().tiled) s.settings.repeat = 1;
    s.orbit = initialOrbit(textures.info(), options.view, s.settings.repeat);
    s.rectified = options.view.rectified;
    const float length = glm::length(s.settings.light);
    if (!std::isfinite(length) || std::abs(length - 1.0f) > 1e-3f)
        throw Error("viewer: the light direction must be a unit vector");
    sphericalAngles(s.settings.light, s.light_theta, s.light_phi);
    if (s.light_theta > 0.5f * kPi) throw Error("--light: theta must be in [0, 90] degrees");
    // keep the caller's exact vector: updateLight() would round it through the angles
    s.show_panel = options.show_panel;
    s.vsync = options.vsync;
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

void requireFolder(const fs::path& path, const char* what) {
    const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
    if (!fs::is_directory(dir))
        throw Error(std::string(what) + " " + path.string() + ": folder " + dir.string() +
                    " does not exist");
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

}  // namespace

int runViewer(const fs::path& package_path, const ViewerOptions& options) {
    if (options.frames < 0) throw Error("--frames must be >= 0");
    if (options.view.width < 1 || options.view.height < 1 || options.view.width > 16384 ||
        options.view.height > 16384)
        throw Error("window size " + std::to_string(options.view.width) + "x" +
                    std::to_string(options.view.height) + " outside 1x1 .. 16384x16384");
    if (!options.screenshot.empty()) requireFolder(options.screenshot, "--screenshot");
    const bool interactive = options.frames == 0 && options.screenshot.empty();
    const int frame_limit = interactive ? 0 : std::max(options.frames, 1);

    // The package first: a missing or corrupt file is the error to report even without a
    // display.
    const Package package = readPackage(package_path);

    GlfwSession glfw;
    Window window(options.view.width, options.view.height,
                  "btf-view - " + package_path.filename().string(), options.debug_context);
    DebugMessages debug(options.debug_context);
    const std::string gl_renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    logVerbose("btf-view: " + gl_renderer + ", OpenGL " +
               reinterpret_cast<const char*>(glGetString(GL_VERSION)) + " (GLFW window)");

    ViewerState state;
    KeyTarget key_target;
    glfwSetWindowUserPointer(window.get(), &key_target);
    glfwSetKeyCallback(window.get(), &onKey);  // before ImGui, which chains it
    ImGuiSession imgui(window.get());

    // GL objects, destroyed (in reverse order) while the context still exists.
    PackageTextures textures(package);
    ReliefRenderer relief(textures);
    std::unique_ptr<BtfRenderer> btf;
    if (textures.hasBtf()) btf = std::make_unique<BtfRenderer>(textures);
    // A curved package (torus, sphere) is drawn by the curved renderer in every mode.
    std::unique_ptr<CurvedRenderer> curved;
    if (const std::optional<BaseSurface> base = packageBase(package.info))
        curved = std::make_unique<CurvedRenderer>(textures, *base);
    DisplayPass display;
    std::unique_ptr<FloatFramebuffer> framebuffer;
    if (const std::string e = debug.take(); !e.empty())
        throw Error("GL error while uploading the package: " + e);
    logVerbose(textureTable(textures.textures()));

    state = initialState(options, textures);
    if (curved && state.rectified)
        throw Error("--rectified: a curved base has no rectified framing (use --view)");
    const ViewerState initial = state;
    RenderSettings last_good = state.settings;
    key_target = {&state, &textures};
    glfwSwapInterval(state.vsync ? 1 : 0);
    bool vsync = state.vsync;

    ViewerStats stats;
    stats.textures = &textures;
    stats.package_name = package_path.string();
    stats.gl_renderer = gl_renderer;
    FrameClock clock;
    double surface_ms_sum = 0.0;
    int surface_ms_count = 0;
    double total_surface_ms = 0.0;  // over the whole run, for the closing line
    Timer run_timer;
    int frames = 0;
    while (!glfwWindowShouldClose(window.get()) && !state.quit_requested) {
        glfwPollEvents();
        int width = 0, height = 0;
        glfwGetFramebufferSize(window.get(), &width, &height);
        if (width <= 0 || height <= 0) {  // minimized: nothing to draw, wait for events
            glfwWaitEvents();
            continue;
        }
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        applyMouse(state, ImGui::GetIO());
        if (state.reset_requested) {
            state.orbit = initial.orbit;
            state.light_theta = initial.light_theta;
            state.light_phi = initial.light_phi;
            state.settings.light = initial.settings.light;
            state.reset_requested = false;
        }

        // The surface, as HeadlessRenderer draws it: cleared to A = 0, then one pass, at the
        // render scale (a scripted run always renders at the window's size).
        const float scale = interactive ? state.render_scale : 1.0f;
        const int image_width = std::max(1, int(std::lround(float(width) * scale)));
        const int image_height = std::max(1, int(std::lround(float(height) * scale)));
        if (!framebuffer || framebuffer->width() != image_width ||
            framebuffer->height() != image_height)
            framebuffer = std::make_unique<FloatFramebuffer>(image_width, image_height);
        if (curved) state.rectified = false;  // the panel's switch: no rectified framing
        const Camera camera = viewerCamera(state, textures.info(), image_width, image_height);
        try {
            // a curved base's lod counts the distance in tiles of the mean size (BaseSurface
            // heightScale, curved_common.glsl curvedLod)
            const float tile = curved ? curved->base().heightScale() : 1.0f;
            stats.centre_lod =
                levelOfDetail(camera, textures, state.settings, state.orbit.distance / tile);
            framebuffer->bind();
            glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
            glClearDepth(1.0);
            glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
            // Timed as HeadlessRenderer::time (wall time up to glFinish), so the panel shows
            // the figure btf-view --headless --frames reports; a GPU timer query would not
            // do on llvmpipe, which renders at the flush rather than inside the query.
            glFinish();
            Timer surface_timer;
            if (curved)
                curved->draw(camera, state.settings);
            else if (state.settings.mode == RenderMode::Relief || !btf)
                relief.draw(camera, state.settings);
            else
                btf->draw(camera, state.settings);
            glFinish();
            const double surface_ms = 1000.0 * surface_timer.seconds();
            surface_ms_sum += surface_ms;
            total_surface_ms += surface_ms;
            ++surface_ms_count;
            if (const std::string e = debug.take(); !e.empty())
                throw Error("GL error while drawing: " + e);
            last_good = state.settings;
        } catch (const Error& e) {
            // The first frame and a scripted run have nothing better to show: report it.
            if (!interactive || frames == 0) throw;
            logInfo(std::string("btf-view: ") + e.what());
            stats.error = e.what();
            state.settings = last_good;
            debug.take();
        }

        display.draw(*framebuffer, width, height, state.exposure_stops, state.srgb);
        if (state.screenshot_requested) {  // key P: what the window shows, without the panel
            state.screenshot_requested = false;
            try {
                const fs::path name = nextScreenshotName();
                writeImage(name, readDisplayImage(width, height));
                logInfo("btf-view: wrote " + name.string());
            } catch (const Error& e) {  // e.g. a read-only folder: say so, keep running
                logInfo(std::string("btf-view: ") + e.what());
                stats.error = e.what();
            }
        }
        stats.width = image_width;
        stats.height = image_height;
        drawViewerPanel(state, stats);
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        ++frames;

        const bool last_frame = frame_limit > 0 && frames >= frame_limit;
        if (last_frame && !options.screenshot.empty())
            writeImage(options.screenshot, readSurfaceImage(*framebuffer));
        glfwSwapBuffers(window.get());
        if (!interactive) {
            glFinish();  // so the frame count and times are of finished frames
            if (const std::string e = debug.take(); !e.empty())
                throw Error("GL error while drawing: " + e);
        }
        if (clock.tick()) {
            stats.fps = clock.fps();
            stats.frame_ms = clock.frameMs();
            if (surface_ms_count > 0) stats.surface_ms = surface_ms_sum / surface_ms_count;
            surface_ms_sum = 0.0;
            surface_ms_count = 0;
        }
        if (state.vsync != vsync) {
            vsync = state.vsync;
            glfwSwapInterval(vsync ? 1 : 0);
        }
        if (last_frame) break;
    }
    if (!interactive) {
        const double seconds = run_timer.seconds();
        const double n = double(std::max(frames, 1));
        char line[160];
        std::snprintf(line, sizeof line,
                      "btf-view: %d frames in a %dx%d window, %.2f ms/frame, surface pass %.2f ms",
                      frames, stats.width, stats.height, 1000.0 * seconds / n,
                      total_surface_ms / n);
        logInfo(line);
    }
    key_target = {};
    return 0;
}

}  // namespace btf
