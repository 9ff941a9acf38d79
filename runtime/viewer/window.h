// The viewer's window: GLFW, an OpenGL 4.5 core context current on this thread, its GL debug
// log (runtime/gl_debug.h, the same rules as the headless context's), and the ImGui session
// drawn into it. Internal to the viewer library.
#pragma once

#include "runtime/gl_debug.h"

#include <optional>
#include <string>
#include <vector>

struct GLFWwindow;

namespace btf {

// glfwInit / glfwTerminate. Throws Error "no display for a window (use --headless): ..."
class GlfwSession {
public:
    GlfwSession();
    ~GlfwSession();
    GlfwSession(const GlfwSession&) = delete;
    GlfwSession& operator=(const GlfwSession&) = delete;
};

class WindowContext {
public:
    // A width x height window (screen coordinates) with no depth buffer (the renderers draw
    // into their own framebuffer). `debug`: a debug context, messages synchronous. Throws
    // Error "no display for a window (use --headless): ...", "OpenGL 4.5 core not available
    // for a window: ..." or "cannot open an OpenGL 4.5 core window: ...".
    WindowContext(int width, int height, const std::string& title, bool debug);
    ~WindowContext();
    WindowContext(const WindowContext&) = delete;
    WindowContext& operator=(const WindowContext&) = delete;

    GLFWwindow* get() const { return window_; }
    std::string renderer() const;  // GL_RENDERER

    std::vector<std::string> takeErrors() { return debug_log_->take(); }
    // Throws Error "GL error after WHAT: first message (+N more)" if there were errors.
    void checkErrors(const std::string& what) { debug_log_->check(what); }

private:
    GlfwSession glfw_;
    GLFWwindow* window_ = nullptr;
    std::optional<GlDebugLog> debug_log_;
};

// ImGui with its GLFW and OpenGL 3 backends on `window`, which must outlive it. Installs
// ImGui's GLFW callbacks, chaining any set before (the viewer's key callback).
class ImGuiSession {
public:
    explicit ImGuiSession(GLFWwindow* window);
    ~ImGuiSession();
    ImGuiSession(const ImGuiSession&) = delete;
    ImGuiSession& operator=(const ImGuiSession&) = delete;
};

}  // namespace btf
