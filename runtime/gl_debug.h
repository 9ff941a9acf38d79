// One rule set for a GL context's debug messages (GL_KHR_debug, core since 4.3), used by the
// headless EGL context (runtime/gl_context.h) and the viewer's window (runtime/viewer/).
//
// Rules:
//   - type ERROR or severity HIGH: kept for take() / check() (the first kMaxKept of them,
//     the rest counted), so a caller turns them into one Error;
//   - shader compiler messages: logVerbose only (GlProgram already throws the info log as an
//     Error naming file:line);
//   - anything else but notifications: logVerbose "GL <type> <id>: message";
//   - take() also drains glGetError (one flag per error kind: a few calls empty it).
#pragma once

#include <glad/gl.h>

#include <string>
#include <vector>

namespace btf {

class GlDebugLog {
public:
    static constexpr size_t kMaxKept = 16;

    // Registers the callback on the current context; `synchronous` makes a message arrive
    // inside the call that caused it (for a debugger's stack). The log must not move while
    // registered, and must be detached (or its context destroyed) before it is.
    explicit GlDebugLog(bool synchronous);
    ~GlDebugLog() = default;
    GlDebugLog(const GlDebugLog&) = delete;
    GlDebugLog& operator=(const GlDebugLog&) = delete;

    // Unregisters the callback; its context must be current.
    void detach();

    // The errors since the last call (driver messages, then glGetError codes), cleared.
    std::vector<std::string> take();
    // take() as one line, "first message (+N more)", or "" when there were none.
    std::string takeLine();
    // Throws Error "GL error after WHAT: first message (+N more)" when take() is not empty.
    void check(const std::string& what);

private:
    static void GLAPIENTRY callback(GLenum source, GLenum type, GLuint id, GLenum severity,
                                    GLsizei length, const GLchar* message, const void* user);

    std::vector<std::string> errors_;
    size_t dropped_ = 0;  // errors past kMaxKept since the last take()
};

}  // namespace btf
