// QuadStack GL — headless OpenGL 4.5 core contexts (EGL device, EGL surfaceless, X11).
//
// EGL first: it needs no display server, works with Mesa (llvmpipe or a GPU driver)
// through the surfaceless platform and with NVIDIA's driver through the device
// platform. Without EGL (or without a 4.5 context from it) a hidden GLFW window on
// $DISPLAY (e.g. Xvfb) gives a GLX context. libepoxy resolves GL functions for either.
#include "qs/gl/context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <cstring>
#include <sstream>
#include <vector>

namespace qs::gl {

namespace {

bool hasExtension(const char* list, const char* name) {
    if (!list) return false;
    const size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

std::string eglErrorName(EGLint e) {
    switch (e) {
        case EGL_SUCCESS: return "EGL_SUCCESS";
        case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
        case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
        case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
        case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
        case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
        case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
        case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
        case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
        case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
        default: {
            std::ostringstream s;
            s << "EGL error 0x" << std::hex << e;
            return s.str();
        }
    }
}

std::string glfwLastError() {
    const char* d = nullptr;
    const int code = glfwGetError(&d);
    if (code == GLFW_NO_ERROR) return "no GLFW error reported";
    return d ? std::string(d) : "GLFW error " + std::to_string(code);
}

}  // namespace

struct Context::Impl {
    Platform platform = Platform::kAuto;
    std::string description;
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    GLFWwindow* window = nullptr;

    ~Impl() {
        if (context != EGL_NO_CONTEXT) {
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            eglDestroyContext(display, context);
        }
        if (display != EGL_NO_DISPLAY) eglTerminate(display);
        if (window) {
            glfwDestroyWindow(window);
            glfwTerminate();
        }
    }
};

namespace {

// A 4.5 core context on an initialised EGL display, current without a surface.
Status eglContextOn(Context::Impl& impl, EGLDisplay dpy) {
    EGLint major = 0, minor = 0;
    if (!eglInitialize(dpy, &major, &minor)) return {ErrorCode::kUnsupported, "eglInitialize: " + eglErrorName(eglGetError())};
    impl.display = dpy;
    const char* ext = eglQueryString(dpy, EGL_EXTENSIONS);
    if (!hasExtension(ext, "EGL_KHR_surfaceless_context"))
        return {ErrorCode::kUnsupported, "the display lacks EGL_KHR_surfaceless_context"};
    if (!eglBindAPI(EGL_OPENGL_API)) return {ErrorCode::kUnsupported, "eglBindAPI(EGL_OPENGL_API): " + eglErrorName(eglGetError())};
    EGLConfig config = nullptr;
    const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
    EGLint count = 0;
    if (!eglChooseConfig(dpy, want, &config, 1, &count) || count == 0) {
        if (!hasExtension(ext, "EGL_KHR_no_config_context"))
            return {ErrorCode::kUnsupported, "no EGL config renders OpenGL"};
        config = nullptr;  // EGL_NO_CONFIG_KHR
    }
    const EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    impl.context = eglCreateContext(dpy, config, EGL_NO_CONTEXT, attrs);
    if (impl.context == EGL_NO_CONTEXT)
        return {ErrorCode::kUnsupported, "eglCreateContext (OpenGL 4.5 core): " + eglErrorName(eglGetError())};
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, impl.context))
        return {ErrorCode::kUnsupported, "eglMakeCurrent: " + eglErrorName(eglGetError())};
    return checkCurrentVersion();
}

Status tryEglDevice(Context::Impl& impl) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!hasExtension(client, "EGL_EXT_platform_device") || !hasExtension(client, "EGL_EXT_device_enumeration"))
        return {ErrorCode::kUnsupported, "EGL lacks EGL_EXT_platform_device / EGL_EXT_device_enumeration"};
    EGLDeviceEXT devices[16];
    EGLint n = 0;
    if (!eglQueryDevicesEXT(16, devices, &n) || n == 0) return {ErrorCode::kUnsupported, "no EGL device"};
    std::string why;
    for (EGLint i = 0; i < n; ++i) {
        EGLDisplay dpy = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (dpy == EGL_NO_DISPLAY) {
            why += "device " + std::to_string(i) + ": no display; ";
            continue;
        }
        Context::Impl attempt;
        const Status s = eglContextOn(attempt, dpy);
        if (s) {
            std::swap(impl.display, attempt.display);
            std::swap(impl.context, attempt.context);
            return s;
        }
        why += "device " + std::to_string(i) + ": " + s.message() + "; ";
    }
    return {ErrorCode::kUnsupported, why};
}

Status tryEglSurfaceless(Context::Impl& impl) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!hasExtension(client, "EGL_MESA_platform_surfaceless"))
        return {ErrorCode::kUnsupported, "EGL lacks EGL_MESA_platform_surfaceless"};
    EGLDisplay dpy = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (dpy == EGL_NO_DISPLAY) return {ErrorCode::kUnsupported, "no surfaceless display: " + eglErrorName(eglGetError())};
    return eglContextOn(impl, dpy);
}

Status tryX11(Context::Impl& impl) {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display) return {ErrorCode::kUnsupported, "DISPLAY is not set"};
    if (!glfwInit()) return {ErrorCode::kUnsupported, "glfwInit on DISPLAY=" + std::string(display) + ": " + glfwLastError()};
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    impl.window = glfwCreateWindow(16, 16, "qs", nullptr, nullptr);
    if (!impl.window) {
        const std::string why = glfwLastError();
        glfwTerminate();
        return {ErrorCode::kUnsupported, "no OpenGL 4.5 core window on DISPLAY=" + std::string(display) + ": " + why};
    }
    glfwMakeContextCurrent(impl.window);
    return checkCurrentVersion();
}

}  // namespace

Expected<Platform> parsePlatform(const std::string& name) {
    for (Platform p : {Platform::kAuto, Platform::kEglDevice, Platform::kEglSurfaceless, Platform::kX11})
        if (name == platformName(p)) return p;
    return {ErrorCode::kInvalidArgument,
            "unknown GL platform '" + name + "' (expected auto, egl-device, egl-surfaceless or x11)"};
}

const char* platformName(Platform p) {
    switch (p) {
        case Platform::kAuto: return "auto";
        case Platform::kEglDevice: return "egl-device";
        case Platform::kEglSurfaceless: return "egl-surfaceless";
        case Platform::kX11: return "x11";
    }
    return "unknown";
}

std::string currentRendererString() {
    const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return std::string(r ? r : "?") + ", " + (v ? v : "?");
}

Status checkCurrentVersion() {
    const int v = epoxy_gl_version();
    if (v < 45)
        return {ErrorCode::kUnsupported, "OpenGL 4.5 is needed, the context gives " + std::to_string(v / 10) + "." +
                                             std::to_string(v % 10) + " (" + currentRendererString() + ")"};
    return Status::ok();
}

Context::Context(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}
Context::~Context() = default;

Expected<std::unique_ptr<Context>> Context::createHeadless(Platform platform) {
    if (platform == Platform::kAuto) {
        if (const char* env = std::getenv("QS_GL_PLATFORM"); env && *env) {
            QS_ASSIGN_OR_RETURN(platform, parsePlatform(env));
        }
    }
    std::vector<Platform> order;
    if (platform == Platform::kAuto)
        order = {Platform::kEglDevice, Platform::kEglSurfaceless, Platform::kX11};
    else
        order = {platform};
    std::string why;
    for (Platform p : order) {
        auto impl = std::make_unique<Impl>();
        Status s;
        if (p == Platform::kEglDevice)
            s = tryEglDevice(*impl);
        else if (p == Platform::kEglSurfaceless)
            s = tryEglSurfaceless(*impl);
        else
            s = tryX11(*impl);
        if (s) {
            impl->platform = p;
            impl->description = currentRendererString() + ", " + platformName(p);
            return std::unique_ptr<Context>(new Context(std::move(impl)));
        }
        why += std::string(why.empty() ? "" : "; ") + platformName(p) + ": " + s.message();
    }
    return {ErrorCode::kUnsupported, "no OpenGL 4.5 core context (" + why + ")"};
}

Status Context::makeCurrent() {
    if (mImpl->window) {
        glfwMakeContextCurrent(mImpl->window);
        return Status::ok();
    }
    if (!eglMakeCurrent(mImpl->display, EGL_NO_SURFACE, EGL_NO_SURFACE, mImpl->context))
        return {ErrorCode::kUnsupported, "eglMakeCurrent: " + eglErrorName(eglGetError())};
    return Status::ok();
}

Platform Context::platform() const { return mImpl->platform; }
const std::string& Context::description() const { return mImpl->description; }

}  // namespace qs::gl
