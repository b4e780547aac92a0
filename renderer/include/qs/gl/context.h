// QuadStack GL — OpenGL 4.5 core contexts: headless for `qs render --backend gl` and the
// tests, through EGL (the device platform, then Mesa's surfaceless platform) and else
// through an X display (a hidden GLFW window, e.g. under Xvfb). The functions are loaded
// by libepoxy, which works with either kind of context.
#pragma once

#include <memory>
#include <string>

#include "qs/status.h"

namespace qs::gl {

enum class Platform : uint8_t {
    kAuto = 0,            // EGL device, then EGL surfaceless, then X11
    kEglDevice = 1,       // EGL_EXT_platform_device (a GPU without a display server)
    kEglSurfaceless = 2,  // EGL_MESA_platform_surfaceless (Mesa: llvmpipe or a GPU)
    kX11 = 3,             // a hidden GLFW window on $DISPLAY (e.g. Xvfb)
};

// "auto", "egl-device", "egl-surfaceless", "x11"; kInvalidArgument otherwise.
Expected<Platform> parsePlatform(const std::string& name);
const char* platformName(Platform p);

// An OpenGL 4.5 core context that is current on the creating thread while it lives. Not
// thread safe; one per thread.
class Context {
public:
    // Creates a headless context. kAuto tries the platforms in order and, when none gives
    // a 4.5 core context, fails with kUnsupported listing what each one answered. The
    // environment variable QS_GL_PLATFORM (same names as parsePlatform) overrides kAuto.
    static Expected<std::unique_ptr<Context>> createHeadless(Platform platform = Platform::kAuto);
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    // Makes the context current on this thread.
    Status makeCurrent();
    Platform platform() const;
    // "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6, EGL surfaceless".
    const std::string& description() const;

    struct Impl;

private:
    explicit Context(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> mImpl;
};

// GL_RENDERER, GL_VERSION of the current context (for reports).
std::string currentRendererString();

// Checks that the current context is OpenGL 4.5 or newer; kUnsupported naming the version.
Status checkCurrentVersion();

}  // namespace qs::gl
