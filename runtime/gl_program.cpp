#include "runtime/gl_program.h"

#include "core/error.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

namespace btf {
namespace fs = std::filesystem;

namespace {

// Include nesting beyond this is a cycle that the stack check missed or a runaway tree.
constexpr int kMaxIncludeDepth = 32;

std::string readText(const fs::path& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) throw Error("cannot read shader " + path.string());
    std::ostringstream text;
    text << file.rdbuf();
    return text.str();
}

std::string trimLeft(const std::string& line) {
    size_t i = 0;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    return line.substr(i);
}

// "#  include" and "#include" both start a directive.
bool isDirective(const std::string& trimmed, const char* name) {
    if (trimmed.empty() || trimmed[0] != '#') return false;
    const std::string rest = trimLeft(trimmed.substr(1));
    const size_t length = std::char_traits<char>::length(name);
    return rest.compare(0, length, name) == 0 &&
           (rest.size() == length || !std::isalnum(static_cast<unsigned char>(rest[length])));
}

// The name a file is shown by: relative to the shader folder when inside it.
std::string displayName(const fs::path& file, const fs::path& dir) {
    std::error_code error;
    const fs::path relative = fs::relative(file, dir, error);
    if (!error && !relative.empty() && *relative.begin() != "..") return relative.generic_string();
    return file.filename().generic_string();
}

struct Expander {
    fs::path dir;
    ShaderSource out;
    std::vector<fs::path> stack;

    void expand(const fs::path& path, int depth) {
        const int index = int(out.files.size());
        const std::string name = displayName(path, dir);
        out.files.push_back(name);
        stack.push_back(fs::weakly_canonical(path));
        std::istringstream text(readText(path));
        out.text += "#line 1 " + std::to_string(index) + "\n";
        std::string line;
        int line_number = 0;
        while (std::getline(text, line)) {
            ++line_number;
            if (!line.empty() && line.back() == '\r') line.pop_back();
            const std::string trimmed = trimLeft(line);
            const std::string where = name + ":" + std::to_string(line_number);
            if (isDirective(trimmed, "version")) {
                out.text += "\n";  // the loader's own #version is first; keep the numbering
            } else if (isDirective(trimmed, "include")) {
                const size_t open = trimmed.find('"');
                const size_t close = open == std::string::npos ? open : trimmed.find('"', open + 1);
                if (close == std::string::npos || close == open + 1) {
                    throw Error(where + ": malformed #include (want #include \"file\")");
                }
                const std::string target = trimmed.substr(open + 1, close - open - 1);
                const fs::path found = resolve(target, path.parent_path());
                if (found.empty()) throw Error(where + ": cannot find include \"" + target + "\"");
                if (depth >= kMaxIncludeDepth ||
                    std::find(stack.begin(), stack.end(), fs::weakly_canonical(found)) !=
                        stack.end()) {
                    throw Error(where + ": #include cycle through \"" + target + "\"");
                }
                expand(found, depth + 1);
                out.text +=
                    "#line " + std::to_string(line_number + 1) + " " + std::to_string(index) + "\n";
            } else {
                out.text += line + "\n";
            }
        }
        stack.pop_back();
    }

    fs::path resolve(const std::string& target, const fs::path& including_dir) const {
        for (const fs::path& base : {including_dir, dir, defaultShaderDir()}) {
            const fs::path candidate = base / target;
            std::error_code error;
            if (fs::is_regular_file(candidate, error)) return candidate;
        }
        return {};
    }
};

// The first line of a log that reports an error, else its first non-empty line.
std::string firstError(const std::string& log) {
    std::istringstream lines(log);
    std::string line, first;
    while (std::getline(lines, line)) {
        if (line.empty()) continue;
        if (first.empty()) first = line;
        std::string lower = line;
        std::transform(lower.begin(), lower.end(), lower.begin(),
                       [](unsigned char c) { return char(std::tolower(c)); });
        if (lower.find("error") != std::string::npos) return line;
    }
    return first.empty() ? "(the driver gave no log)" : first;
}

std::string infoLog(GLuint object, bool is_program) {
    GLint length = 0;
    if (is_program) {
        glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
    } else {
        glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    }
    std::string log(size_t(std::max(length, 1)), '\0');
    if (is_program) {
        glGetProgramInfoLog(object, GLsizei(log.size()), nullptr, log.data());
    } else {
        glGetShaderInfoLog(object, GLsizei(log.size()), nullptr, log.data());
    }
    log.resize(std::strlen(log.c_str()));
    return log;
}

GLuint compileShader(GLenum stage, const std::string& file, const std::vector<std::string>& defines,
                     const fs::path& dir) {
    const ShaderSource source = loadShaderSource(file, defines, dir);
    const GLuint shader = glCreateShader(stage);
    const char* text = source.text.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
        const std::string log = mapShaderLog(infoLog(shader, false), source.files);
        glDeleteShader(shader);
        throw Error("cannot compile " + file + ": " + firstError(log));
    }
    return shader;
}

GLuint linkProgram(const std::vector<GLuint>& shaders, const std::string& what) {
    const GLuint program = glCreateProgram();
    for (GLuint shader : shaders) glAttachShader(program, shader);
    glLinkProgram(program);
    for (GLuint shader : shaders) {
        glDetachShader(program, shader);
        glDeleteShader(shader);
    }
    GLint ok = GL_FALSE;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
        const std::string log = infoLog(program, true);
        glDeleteProgram(program);
        throw Error("cannot link " + what + ": " + firstError(log));
    }
    return program;
}

}  // namespace

fs::path defaultShaderDir() {
    if (const char* dir = std::getenv("BTF_SHADER_DIR"); dir && *dir) return dir;
    return BTF_SHADER_DIR;
}

ShaderSource loadShaderSource(const std::string& name, const std::vector<std::string>& defines,
                              const fs::path& dir) {
    Expander expander;
    expander.dir = dir;
    std::string header = "#version 450 core\n";
    for (std::string define : defines) {
        std::replace(define.begin(), define.end(), '=', ' ');
        header += "#define " + define + "\n";
    }
    const fs::path path = dir / name;
    std::error_code error;
    if (!fs::is_regular_file(path, error)) throw Error("cannot read shader " + path.string());
    expander.expand(path, 0);
    expander.out.text = header + expander.out.text;
    return expander.out;
}

std::string mapShaderLog(const std::string& log, const std::vector<std::string>& files) {
    // Mesa "0:12(5): error", NVIDIA "0(12) : error", AMD/Intel "ERROR: 0:12: ..."
    static const std::regex mesa(R"(^(\s*)(\d+):(\d+)\((\d+)\))");
    static const std::regex nvidia(R"(^(\s*)(\d+)\((\d+)\))");
    static const std::regex generic(R"(^(\s*(?:ERROR|WARNING): )(\d+):(\d+))");
    auto fileName = [&](const std::string& index) {
        const size_t i = size_t(std::stoul(index));
        return i < files.size() ? files[i] : index;
    };
    std::istringstream lines(log);
    std::string line, mapped;
    while (std::getline(lines, line)) {
        std::smatch match;
        if (std::regex_search(line, match, mesa)) {
            line = match[1].str() + fileName(match[2]) + ":" + match[3].str() + "(" +
                   match[4].str() + ")" + match.suffix().str();
        } else if (std::regex_search(line, match, nvidia)) {
            line =
                match[1].str() + fileName(match[2]) + ":" + match[3].str() + match.suffix().str();
        } else if (std::regex_search(line, match, generic)) {
            line =
                match[1].str() + fileName(match[2]) + ":" + match[3].str() + match.suffix().str();
        }
        mapped += line + "\n";
    }
    return mapped;
}

GlProgram GlProgram::compute(const std::string& file, const std::vector<std::string>& defines,
                             const fs::path& dir) {
    return GlProgram(linkProgram({compileShader(GL_COMPUTE_SHADER, file, defines, dir)}, file));
}

GlProgram GlProgram::graphics(const std::string& vertex_file, const std::string& fragment_file,
                              const std::vector<std::string>& defines, const fs::path& dir) {
    const GLuint vertex = compileShader(GL_VERTEX_SHADER, vertex_file, defines, dir);
    GLuint fragment = 0;
    try {
        fragment = compileShader(GL_FRAGMENT_SHADER, fragment_file, defines, dir);
    } catch (...) {
        glDeleteShader(vertex);
        throw;
    }
    return GlProgram(linkProgram({vertex, fragment}, vertex_file + " + " + fragment_file));
}

GlProgram::GlProgram(GlProgram&& other) noexcept : id_(other.id_) {
    other.id_ = 0;
}

GlProgram& GlProgram::operator=(GlProgram&& other) noexcept {
    if (this != &other) {
        if (id_) glDeleteProgram(id_);
        id_ = other.id_;
        other.id_ = 0;
    }
    return *this;
}

GlProgram::~GlProgram() {
    if (id_) glDeleteProgram(id_);
}

void GlProgram::use() const {
    glUseProgram(id_);
}

GLint GlProgram::uniformLocation(const char* name) const {
    return glGetUniformLocation(id_, name);
}

}  // namespace btf
