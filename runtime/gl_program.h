// GLSL programs from the files in shaders/: textual #include resolution, #version and
// #define injection, compile and link errors that name the file and line.
//
// Source layout handed to the driver:
//   #version 450 core
//   #define NAME VALUE            (one per requested define)
//   #line 1 0                     (then the file's text; each `#include "x.glsl"` line is
//   ...                            replaced by `#line 1 K`, x.glsl's text, `#line N+1 0`)
// where K is x.glsl's index in ShaderSource::files. The driver's log ("0:12(5): error: ...")
// is rewritten with those names ("main.comp:12(5): error: ...").
#pragma once

#include <glad/gl.h>

#include <filesystem>
#include <string>
#include <vector>

namespace btf {

// The shader folder: $BTF_SHADER_DIR if set, else the source tree's shaders/ (BTF_SHADER_DIR
// compile definition).
std::filesystem::path defaultShaderDir();

struct ShaderSource {
    std::string text;                // what glShaderSource receives
    std::vector<std::string> files;  // source-string number -> file name (relative to dir)
};

// Reads `name` (relative to `dir`) and resolves its includes. An include is a line
// `#include "file"` (leading blanks allowed); `file` is looked up next to the including file,
// then in `dir`, then in defaultShaderDir(). A #version line in a file is dropped (the loader
// writes its own). `defines` entries are "NAME" or "NAME VALUE" (or "NAME=VALUE").
// Throws Error naming the file and line for a missing file, a bad #include or a cycle.
ShaderSource loadShaderSource(const std::string& name, const std::vector<std::string>& defines = {},
                              const std::filesystem::path& dir = defaultShaderDir());

// Rewrites "N:LINE" / "N(LINE)" locations of a driver log (Mesa, NVIDIA, AMD/Intel forms)
// into "files[N]:LINE".
std::string mapShaderLog(const std::string& log, const std::vector<std::string>& files);

// A linked program object. Requires a current GL 4.5 context for its whole life.
class GlProgram {
public:
    // A compute program from one file. Throws Error "cannot compile FILE: FILE:LINE: ..." or
    // "cannot link ...: ..." with the first error of the driver's log.
    static GlProgram compute(const std::string& file, const std::vector<std::string>& defines = {},
                             const std::filesystem::path& dir = defaultShaderDir());
    // A vertex + fragment program.
    static GlProgram graphics(const std::string& vertex_file, const std::string& fragment_file,
                              const std::vector<std::string>& defines = {},
                              const std::filesystem::path& dir = defaultShaderDir());

    GlProgram(GlProgram&& other) noexcept;
    GlProgram& operator=(GlProgram&& other) noexcept;
    GlProgram(const GlProgram&) = delete;
    GlProgram& operator=(const GlProgram&) = delete;
    ~GlProgram();

    GLuint id() const { return id_; }
    void use() const;
    // Location of an active uniform, or -1 (glGetUniformLocation).
    GLint uniformLocation(const char* name) const;

private:
    explicit GlProgram(GLuint id) : id_(id) {}
    GLuint id_ = 0;
};

}  // namespace btf
