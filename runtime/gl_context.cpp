#include "runtime/gl_context.h"

#include "core/error.h"
#include "core/log.h"

#include <glad/egl.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>

#if defined(__SANITIZE_ADDRESS__)
#define BTF_LEAK_CHECKED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BTF_LEAK_CHECKED 1
#endif
#endif
#ifdef BTF_LEAK_CHECKED
#include <dlfcn.h>
#include <link.h>
#endif

namespace btf {
namespace {

#ifdef BTF_LEAK_CHECKED
// eglTerminate unloads Mesa's driver, and what it keeps in its statics for the process (its
// executable-memory heap, never freed) is then reported by LeakSanitizer from an unmapped
// library that no suppression can name. Sanitizer builds keep every loaded library until exit.
void keepLibrariesLoaded() {
    std::vector<std::string> names;
    dl_iterate_phdr(
        [](dl_phdr_info* info, size_t, void* out) {
            if (info->dlpi_name && *info->dlpi_name)
                static_cast<std::vector<std::string>*>(out)->push_back(info->dlpi_name);
            return 0;
        },
        &names);
    // RTLD_NOLOAD: only the libraries already there, now never unloaded (RTLD_NODELETE)
    for (const std::string& name : names)
        dlopen(name.c_str(), RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE);
}
#endif

// EGL displays are per-platform singletons and eglTerminate ends every context on one, so
// the last GlContext using a display terminates it.
std::map<EGLDisplay, int>& displayUsers() {
    static std::map<EGLDisplay, int> users;
    return users;
}

bool hasExtension(const char* list, const char* name) {
    if (!list) return false;
    const size_t length = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += length) {
        const bool starts = p == list || p[-1] == ' ';
        const bool ends = p[length] == '\0' || p[length] == ' ';
        if (starts && ends) return true;
    }
    return false;
}

std::string hex(unsigned value) {
    char text[16];
    std::snprintf(text, sizeof(text), "0x%04X", value);
    return text;
}

std::string eglErrorText() {
    return "EGL error " + hex(unsigned(eglGetError()));
}

bool initialize(EGLDisplay display) {
    if (display == EGL_NO_DISPLAY) return false;
    EGLint major = 0, minor = 0;
    return eglInitialize(display, &major, &minor) == EGL_TRUE;
}

// Opens the first EGL display that initializes, in the order of gl_context.h.
EGLDisplay openDisplay(std::string& platform) {
    // Client functions and extensions first (eglGetPlatformDisplayEXT, eglQueryDevicesEXT);
    // EGL 1.5's eglGetPlatformDisplay is not called: through glad before a display exists
    // it is not safe on every driver.
    if (!gladLoaderLoadEGL(EGL_NO_DISPLAY)) throw Error("no EGL display: cannot load libEGL");
    const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const bool platform_base = eglGetPlatformDisplayEXT != nullptr &&
                               hasExtension(client_extensions, "EGL_EXT_platform_base");

    std::vector<std::string> order = {"surfaceless", "device", "default"};
    if (const char* forced = std::getenv("BTF_EGL_PLATFORM"); forced && *forced) {
        if (std::strcmp(forced, "surfaceless") && std::strcmp(forced, "device") &&
            std::strcmp(forced, "default")) {
            throw Error(std::string("BTF_EGL_PLATFORM: unknown platform '") + forced +
                        "' (surfaceless, device or default)");
        }
        order = {forced};
    }
    for (const std::string& name : order) {
        if (name == "surfaceless" && platform_base &&
            hasExtension(client_extensions, "EGL_MESA_platform_surfaceless")) {
            EGLDisplay display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA,
                                                          EGL_DEFAULT_DISPLAY, nullptr);
            if (initialize(display)) return platform = name, display;
        } else if (name == "device" && platform_base && eglQueryDevicesEXT != nullptr &&
                   hasExtension(client_extensions, "EGL_EXT_platform_device")) {
            EGLDeviceEXT devices[16];
            EGLint count = 0;
            if (eglQueryDevicesEXT(16, devices, &count) == EGL_TRUE) {
                for (EGLint i = 0; i < count; ++i) {
                    EGLDisplay display =
                        eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
                    if (initialize(display)) return platform = name, display;
                }
            }
        } else if (name == "default") {
            EGLDisplay display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
            if (initialize(display)) return platform = name, display;
        }
    }
    throw Error("no EGL display (tried " +
                std::string(order.size() == 1 ? order[0] : "surfaceless, device, default") + "; " +
                eglErrorText() + ")");
}

EGLConfig chooseConfig(EGLDisplay display) {
    // No surface type is needed (we render to framebuffer objects): EGL_SURFACE_TYPE 0
    // matches every config, including surfaceless-only ones (the default asks for windows).
    const EGLint attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0,
                                 EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (eglChooseConfig(display, attributes, &config, 1, &count) == EGL_TRUE && count > 0) {
        return config;
    }
    if (GLAD_EGL_KHR_no_config_context) return EGL_NO_CONFIG_KHR;
    throw Error("OpenGL 4.5 core not available: no EGL config renders OpenGL (" + eglErrorText() +
                ")");
}

EGLContext createContext(EGLDisplay display, EGLConfig config, bool debug) {
    const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                 4,
                                 EGL_CONTEXT_MINOR_VERSION,
                                 5,  // what the runtime needs; a higher version may be refused
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                 EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                 EGL_CONTEXT_FLAGS_KHR,
                                 debug ? EGL_CONTEXT_OPENGL_DEBUG_BIT_KHR : 0,
                                 EGL_NONE};
    return eglCreateContext(display, config, EGL_NO_CONTEXT, attributes);
}

// After a 4.5 core context was refused: what the driver does offer, for the message.
std::string offeredVersion(EGLDisplay display, EGLConfig config) {
    const EGLint none[] = {EGL_NONE};
    EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, none);
    if (context == EGL_NO_CONTEXT) return "no OpenGL context at all (" + eglErrorText() + ")";
    std::string version = "unknown version";
    if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) == EGL_TRUE &&
        gladLoaderLoadGL() && glGetString) {
        if (const GLubyte* text = glGetString(GL_VERSION))
            version = "OpenGL " + std::string(reinterpret_cast<const char*>(text));
    }
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, context);
    return version;
}

}  // namespace

GlContext::GlContext(bool debug) {
    EGLDisplay display = openDisplay(platform_);
    display_ = display;
    ++displayUsers()[display];
    try {
        // Display extensions and EGL 1.5 entry points, now that a display exists.
        if (!gladLoaderLoadEGL(display)) throw Error("no EGL display: cannot load EGL for it");
        if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
            throw Error("OpenGL 4.5 core not available: EGL cannot bind OpenGL (" + eglErrorText() +
                        ")");
        }
        EGLConfig config = chooseConfig(display);
        EGLContext context = createContext(display, config, debug);
        // some drivers refuse debug contexts: a plain one still reports through KHR_debug
        if (context == EGL_NO_CONTEXT && debug) context = createContext(display, config, false);
        if (context == EGL_NO_CONTEXT) {
            throw Error("OpenGL 4.5 core not available: got " + offeredVersion(display, config));
        }
        context_ = context;
        // surfaceless: no default framebuffer, we render into framebuffer objects
        if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
            throw Error("OpenGL 4.5 core not available: cannot make the context current (" +
                        eglErrorText() + ")");
        }
        const int version = gladLoaderLoadGL();
        if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 45) {
            throw Error("OpenGL 4.5 core not available: got " + this->version());
        }
    } catch (...) {
        release();
        throw;
    }

    debug_log_.emplace(debug);
    logVerbose("GL: " + renderer() + ", " + version() + " (EGL " + platform_ + ")");
}

GlContext::~GlContext() {
    release();
}

void GlContext::release() {
    EGLDisplay display = display_;
    if (!display) return;
    if (context_) {
        if (eglGetCurrentContext() == context_) {
            if (debug_log_) debug_log_->detach();
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        }
        // a callback left registered dies with the context it was registered on
        eglDestroyContext(display, context_);
        context_ = nullptr;
    }
    debug_log_.reset();
    auto& users = displayUsers();
    if (--users[display] <= 0) {
        users.erase(display);
#ifdef BTF_LEAK_CHECKED
        keepLibrariesLoaded();
#endif
        eglTerminate(display);
        // frees this thread's EGL state (the driver keeps it until then)
        eglReleaseThread();
    }
    display_ = nullptr;
}

void GlContext::makeCurrent() {
    if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
        throw Error("eglMakeCurrent failed (" + eglErrorText() + ")");
    }
}

std::string GlContext::renderer() const {
    const GLubyte* text = glGetString(GL_RENDERER);
    return text ? reinterpret_cast<const char*>(text) : "unknown renderer";
}

std::string GlContext::version() const {
    const GLubyte* text = glGetString(GL_VERSION);
    return text ? "OpenGL " + std::string(reinterpret_cast<const char*>(text)) : "unknown version";
}

FloatFramebuffer::FloatFramebuffer(int width, int height) : width_(width), height_(height) {
    if (width <= 0 || height <= 0) {
        throw Error("framebuffer size " + std::to_string(width) + "x" + std::to_string(height) +
                    " is not positive");
    }
    glCreateTextures(GL_TEXTURE_2D, 1, &color_);
    glTextureStorage2D(color_, 1, GL_RGBA32F, width, height);
    glCreateRenderbuffers(1, &depth_);
    glNamedRenderbufferStorage(depth_, GL_DEPTH_COMPONENT32F, width, height);
    glCreateFramebuffers(1, &framebuffer_);
    glNamedFramebufferTexture(framebuffer_, GL_COLOR_ATTACHMENT0, color_, 0);
    glNamedFramebufferRenderbuffer(framebuffer_, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
    const GLenum status = glCheckNamedFramebufferStatus(framebuffer_, GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        release();
        throw Error("float framebuffer " + std::to_string(width) + "x" + std::to_string(height) +
                    " incomplete: status " + hex(status));
    }
}

FloatFramebuffer::~FloatFramebuffer() {
    release();
}

void FloatFramebuffer::release() {
    if (framebuffer_) glDeleteFramebuffers(1, &framebuffer_);
    if (depth_) glDeleteRenderbuffers(1, &depth_);
    if (color_) glDeleteTextures(1, &color_);
    framebuffer_ = depth_ = color_ = 0;
}

void FloatFramebuffer::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glViewport(0, 0, width_, height_);
}

std::vector<float> FloatFramebuffer::readRgba() const {
    const size_t row = size_t(width_) * 4;
    std::vector<float> bottom_up(row * size_t(height_));
    glGetTextureImage(color_, 0, GL_RGBA, GL_FLOAT, GLsizei(bottom_up.size() * sizeof(float)),
                      bottom_up.data());
    std::vector<float> top_down(bottom_up.size());
    for (int y = 0; y < height_; ++y) {
        std::memcpy(&top_down[size_t(y) * row], &bottom_up[size_t(height_ - 1 - y) * row],
                    row * sizeof(float));
    }
    return top_down;
}

}  // namespace btf
