// QuadStack GL — compute programs from the shader files embedded at build time
// (renderer/shaders/*.glsl, *.comp), with compile and link errors reported per file and
// line.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "qs/status.h"

namespace qs::gl {

// One shader source string: a file name (for messages) and its text.
struct ShaderSource {
    std::string name;
    std::string text;
};

// The embedded text of a shader file of renderer/shaders/ by file name, e.g.
// "quadstack.comp"; kNotFound otherwise.
Expected<ShaderSource> embeddedShader(const std::string& name);

// A linked GL program object, deleted with it. Move-only.
class Program {
public:
    Program() = default;
    ~Program();
    Program(Program&& o) noexcept : mId(o.mId) { o.mId = 0; }
    Program& operator=(Program&& o) noexcept;
    Program(const Program&) = delete;
    Program& operator=(const Program&) = delete;

    uint32_t id() const { return mId; }
    // Location of a uniform, -1 when the program has none of that name (optimised out).
    int uniform(const char* name) const;

private:
    friend Expected<Program> compileCompute(std::span<const ShaderSource> sources);
    uint32_t mId = 0;
};

// Compiles and links a compute program from the sources, in order, after a
// "#version 450 core" line (the sources must not have their own). On a compile error
// kInvalidArgument with the compiler's log, each of its source references rewritten as
// FILE:LINE (e.g. "quadstack.comp:212: error: ..."). Needs a current GL 4.5 context.
Expected<Program> compileCompute(std::span<const ShaderSource> sources);

// The same from embedded files by name (common.glsl, ...).
Expected<Program> compileEmbedded(const std::vector<std::string>& names);

}  // namespace qs::gl
