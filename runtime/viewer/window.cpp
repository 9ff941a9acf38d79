#include "runtime/viewer/window.h"

#include "core/error.h"

// glad's GL header before GLFW's, and GLFW told not to include a GL header of its own
#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

namespace btf {
namespace {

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

GLFWwindow* openWindow(int width, int height, const std::string& title, bool debug) {
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, debug ? GLFW_TRUE : GLFW_FALSE);
    // the renderers write depth into their own framebuffer; the window needs none
    glfwWindowHint(GLFW_DEPTH_BITS, 0);
    lastGlfwError() = {};
    GLFWwindow* window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window) {
        const GlfwError& e = lastGlfwError();
        if (e.code == GLFW_VERSION_UNAVAILABLE || e.code == GLFW_API_UNAVAILABLE)
            throw Error("OpenGL 4.5 core not available for a window: " + e.text);
        throw Error("cannot open an OpenGL 4.5 core window: " +
                    (e.text.empty() ? std::string("unknown GLFW error") : e.text));
    }
    return window;
}

}  // namespace

GlfwSession::GlfwSession() {
    glfwSetErrorCallback(&onGlfwError);
    if (!glfwInit())
        throw Error("no display for a window (use --headless): " + lastGlfwError().text);
}

GlfwSession::~GlfwSession() {
    glfwTerminate();
}

WindowContext::WindowContext(int width, int height, const std::string& title, bool debug)
    : window_(openWindow(width, height, title, debug)) {
    glfwMakeContextCurrent(window_);
    const int version = gladLoadGL(glfwGetProcAddress);
    if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 45) {
        glfwDestroyWindow(window_);
        throw Error("OpenGL 4.5 core not available for a window: got " +
                    std::to_string(GLAD_VERSION_MAJOR(version)) + "." +
                    std::to_string(GLAD_VERSION_MINOR(version)));
    }
    debug_log_.emplace(debug);
}

WindowContext::~WindowContext() {
    glfwMakeContextCurrent(window_);
    debug_log_->detach();
    debug_log_.reset();
    glfwDestroyWindow(window_);
}

std::string WindowContext::renderer() const {
    const GLubyte* text = glGetString(GL_RENDERER);
    return text ? reinterpret_cast<const char*>(text) : "unknown renderer";
}

ImGuiSession::ImGuiSession(GLFWwindow* window) {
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

ImGuiSession::~ImGuiSession() {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
}

}  // namespace btf
