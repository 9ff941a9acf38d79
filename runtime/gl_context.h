// Headless OpenGL 4.5 core contexts through EGL (no display server, no window), their GL debug
// log (runtime/gl_debug.h), and a float framebuffer for rendering to memory.
//
// Display: EGL_PLATFORM_SURFACELESS_MESA first (Mesa: llvmpipe in CI, or a GPU's Mesa
// driver), then EGL_PLATFORM_DEVICE_EXT (e.g. NVIDIA's headless EGL), then
// EGL_DEFAULT_DISPLAY. The environment variable BTF_EGL_PLATFORM = surfaceless | device |
// default forces one of them (for a machine where a vendor's driver sits behind another).
#pragma once

#include "runtime/gl_debug.h"

#include <glad/gl.h>

#include <optional>
#include <string>
#include <vector>

namespace btf {

class GlContext {
public:
    // Creates the context and makes it current on this thread. `debug` asks for a debug
    // context (GL_KHR_debug reports everything, synchronously); without it debug output is
    // still enabled where the driver offers it. Throws Error: "no EGL display", "OpenGL 4.5
    // core not available: got ...", or the failing EGL call.
    explicit GlContext(bool debug = true);
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    void makeCurrent();

    std::string renderer() const;  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    std::string version() const;   // GL_VERSION
    const std::string& platform() const { return platform_; }  // which EGL display was used

    // The context's GlDebugLog: errors since the last call (runtime/gl_debug.h rules).
    std::vector<std::string> takeErrors() { return debug_log_->take(); }
    // Throws Error "GL error after WHAT: first message (+N more)" if there were errors.
    void checkErrors(const std::string& what) { debug_log_->check(what); }

private:
    void release();

    void* display_ = nullptr;  // EGLDisplay
    void* context_ = nullptr;  // EGLContext
    std::string platform_;
    std::optional<GlDebugLog> debug_log_;
};

// A framebuffer with one RGBA32F colour attachment and a 32-bit float depth attachment.
// Requires a current context.
class FloatFramebuffer {
public:
    FloatFramebuffer(int width, int height);
    ~FloatFramebuffer();
    FloatFramebuffer(const FloatFramebuffer&) = delete;
    FloatFramebuffer& operator=(const FloatFramebuffer&) = delete;

    // Binds it for drawing and sets the viewport to its size.
    void bind() const;
    // Colour as RGBA floats, row 0 = the TOP row (as image files store it; GL's row 0 is
    // the bottom one), width * height * 4 values.
    std::vector<float> readRgba() const;

    int width() const { return width_; }
    int height() const { return height_; }
    GLuint framebuffer() const { return framebuffer_; }
    GLuint colorTexture() const { return color_; }

private:
    void release();

    int width_, height_;
    GLuint framebuffer_ = 0, color_ = 0, depth_ = 0;
};

}  // namespace btf
