// QuadStack GL — compute programs from embedded shader files, with errors per file and line.
//
// The sources are joined into one string after "#version 450 core" (compilers differ in
// what they do with several strings and with #line's source number; Mesa ignores it), so
// a compiler reports lines of the joined text, which the known start line of each file
// maps back to FILE:LINE. Log formats: Mesa "0:L(C): error", NVIDIA "0(L) : error".
#include "qs/gl/program.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <regex>
#include <sstream>

namespace qs::gl {

namespace detail {
struct EmbeddedShader {
    const char* name;
    const char* text;
};
extern const EmbeddedShader kEmbeddedShaders[];
extern const size_t kEmbeddedShaderCount;
}  // namespace detail

namespace {

// starts[i]: the line of the joined text where file i begins (1 based).
std::string rewriteLog(const std::string& log, std::span<const ShaderSource> sources, const std::vector<size_t>& starts) {
    static const std::regex mesa(R"(^\d+:(\d+)\((\d+)\))"), nvidia(R"(^\d+\((\d+)\))");
    auto where = [&](const std::string& l) {
        const size_t line = std::stoul(l);
        for (size_t i = sources.size(); i-- > 0;)
            if (line >= starts[i]) return sources[i].name + ":" + std::to_string(line - starts[i] + 1);
        return "line " + l + " (the #version line)";
    };
    std::istringstream in(log);
    std::string out;
    for (std::string line; std::getline(in, line);) {
        std::smatch m;
        if (std::regex_search(line, m, mesa))
            line = where(m[1]) + ":" + m[2].str() + m.suffix().str();
        else if (std::regex_search(line, m, nvidia))
            line = where(m[1]) + m.suffix().str();
        out += line + "\n";
    }
    while (!out.empty() && (out.back() == '\n' || out.back() == '\0')) out.pop_back();
    return out;
}

// The info log of a shader or program object.
std::string infoLog(GLuint id, void (*getIv)(GLuint, GLenum, GLint*), void (*getLog)(GLuint, GLsizei, GLsizei*, GLchar*)) {
    GLint n = 0;
    getIv(id, GL_INFO_LOG_LENGTH, &n);
    std::string s(size_t(std::max(n, 1)), '\0');
    getLog(id, n, nullptr, s.data());
    return s;
}
std::string shaderLog(GLuint shader) { return infoLog(shader, glGetShaderiv, glGetShaderInfoLog); }
std::string programLog(GLuint program) { return infoLog(program, glGetProgramiv, glGetProgramInfoLog); }

std::string namesOf(std::span<const ShaderSource> sources) {
    std::string s;
    for (const auto& src : sources) s += (s.empty() ? "" : " + ") + src.name;
    return s;
}

}  // namespace

Expected<ShaderSource> embeddedShader(const std::string& name) {
    for (size_t i = 0; i < detail::kEmbeddedShaderCount; ++i)
        if (name == detail::kEmbeddedShaders[i].name) return ShaderSource{name, detail::kEmbeddedShaders[i].text};
    return {ErrorCode::kNotFound, "no embedded shader '" + name + "'"};
}

Program::~Program() {
    if (mId) glDeleteProgram(mId);
}

Program& Program::operator=(Program&& o) noexcept {
    if (this != &o) {
        if (mId) glDeleteProgram(mId);
        mId = o.mId;
        o.mId = 0;
    }
    return *this;
}

int Program::uniform(const char* name) const { return glGetUniformLocation(mId, name); }

Expected<Program> compileCompute(std::span<const ShaderSource> sources) {
    std::string text = "#version 450 core\n";
    std::vector<size_t> starts;
    size_t line = 2;
    for (const ShaderSource& src : sources) {
        starts.push_back(line);
        text += src.text;
        if (text.empty() || text.back() != '\n') text += '\n';
        line += size_t(std::count(src.text.begin(), src.text.end(), '\n')) + (src.text.empty() || src.text.back() != '\n');
    }
    const GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
    if (!shader) return {ErrorCode::kUnsupported, "glCreateShader(GL_COMPUTE_SHADER) failed"};
    const char* p = text.c_str();
    glShaderSource(shader, 1, &p, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        const std::string log = rewriteLog(shaderLog(shader), sources, starts);
        glDeleteShader(shader);
        return {ErrorCode::kInvalidArgument, "compiling the compute shader " + namesOf(sources) + ":\n" + log};
    }
    Program prog;
    prog.mId = glCreateProgram();
    glAttachShader(prog.mId, shader);
    glLinkProgram(prog.mId);
    glDeleteShader(shader);
    glGetProgramiv(prog.mId, GL_LINK_STATUS, &ok);
    if (!ok)
        return {ErrorCode::kInvalidArgument,
                "linking the compute shader " + namesOf(sources) + ":\n" + rewriteLog(programLog(prog.mId), sources, starts)};
    return prog;
}

Expected<Program> compileEmbedded(const std::vector<std::string>& names) {
    std::vector<ShaderSource> sources;
    for (const auto& n : names) {
        QS_ASSIGN_OR_RETURN(ShaderSource s, embeddedShader(n));
        sources.push_back(std::move(s));
    }
    return compileCompute(sources);
}

}  // namespace qs::gl
