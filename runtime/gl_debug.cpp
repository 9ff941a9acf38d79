#include "runtime/gl_debug.h"

#include "core/error.h"
#include "core/log.h"

#include <cstdio>
#include <cstring>

namespace btf {
namespace {

const char* debugTypeName(GLenum type) {
    switch (type) {
        case GL_DEBUG_TYPE_ERROR:
            return "error";
        case GL_DEBUG_TYPE_DEPRECATED_BEHAVIOR:
            return "deprecated";
        case GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR:
            return "undefined behaviour";
        case GL_DEBUG_TYPE_PORTABILITY:
            return "portability";
        case GL_DEBUG_TYPE_PERFORMANCE:
            return "performance";
        default:
            return "message";
    }
}

}  // namespace

GlDebugLog::GlDebugLog(bool synchronous) {
    glEnable(GL_DEBUG_OUTPUT);
    if (synchronous) glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(&GlDebugLog::callback, this);
}

void GlDebugLog::detach() {
    glDebugMessageCallback(nullptr, nullptr);
}

void GLAPIENTRY GlDebugLog::callback(GLenum source, GLenum type, GLuint id, GLenum severity,
                                     GLsizei length, const GLchar* message, const void* user) {
    auto* self = static_cast<GlDebugLog*>(const_cast<void*>(user));
    std::string text(message, length >= 0 ? size_t(length) : std::strlen(message));
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    if (source == GL_DEBUG_SOURCE_SHADER_COMPILER) {
        logVerbose("GL shader compiler: " + text);
    } else if (type == GL_DEBUG_TYPE_ERROR || severity == GL_DEBUG_SEVERITY_HIGH) {
        // a driver may repeat one error every frame: keep the first few, count the rest
        if (self->errors_.size() < kMaxKept)
            self->errors_.push_back(text);
        else
            ++self->dropped_;
    } else if (severity != GL_DEBUG_SEVERITY_NOTIFICATION) {
        logVerbose(std::string("GL ") + debugTypeName(type) + " " + std::to_string(id) + ": " +
                   text);
    }
}

std::vector<std::string> GlDebugLog::take() {
    // glGetError keeps one flag per error kind: a few calls drain them all
    for (int i = 0; i < 8; ++i) {
        const GLenum code = glGetError();
        if (code == GL_NO_ERROR) break;
        char text[32];
        std::snprintf(text, sizeof text, "glGetError 0x%04X", unsigned(code));
        errors_.push_back(text);
    }
    std::vector<std::string> errors;
    errors.swap(errors_);
    dropped_ = 0;
    return errors;
}

std::string GlDebugLog::takeLine() {
    const size_t dropped = dropped_;
    const std::vector<std::string> errors = take();
    if (errors.empty()) return "";
    const size_t more = errors.size() - 1 + dropped;
    return more > 0 ? errors.front() + " (+" + std::to_string(more) + " more)" : errors.front();
}

void GlDebugLog::check(const std::string& what) {
    const std::string line = takeLine();
    if (!line.empty()) throw Error("GL error after " + what + ": " + line);
}

}  // namespace btf
