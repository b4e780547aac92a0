// qs view FILE: an interactive viewer on the GL QuadStack ray caster (renderer/). A GLFW
// window shows the frame; a Dear ImGui panel lists the units (attribute values present in
// the file) by name and colour with a visibility toggle and an opacity slider each, the
// mode, the projection and the frame time. Drag to orbit, wheel to zoom, right or middle
// drag to pan, S to save a screenshot. The model is shown with its real proportions and a
// vertical exaggeration, as by qs render (--exaggeration, --ortho). A .qs file is rendered
// from its sections; a .vdb or raw input is converted on the fly. --frames N renders N frames and exits (with --screenshot, after
// saving the last one): the scripted mode of the tests.
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cli.h"
#include "qs/convert/render_io.h"
#include "qs/gl/context.h"
#include "qs/gl/raycaster.h"
#include "world.h"

namespace qs::cli {

namespace {

struct ViewArgs {
    std::string file, screenshot, mode = "surface", size = "1280x720", tf, hide, opacity, exaggeration = "auto";
    uint32_t view = 0;
    unsigned frames = 0, threads = 0;
    bool ortho = false;
    RawInputOptions raw;
    VdbOptions vdb;
};

// One row of the panel: a unit present in the file and the name it is listed by.
struct PanelUnit {
    uint32_t value = 0;
    std::string name;
};

// Orbit camera state: orbitCamera's parameters plus a pan offset of eye and target (display
// space), the display scale of the model's proportions and the projection.
struct Orbit {
    double azimuth = 35, elevation = 30, distance = 1;
    std::array<double, 3> pan{0, 0, 0};
    std::array<double, 3> scale{1, 1, 1};
    bool ortho = false;
};

Camera cameraOf(const Dims& d, const Orbit& o) {
    Camera c = orbitCamera(d, o.scale, o.azimuth, o.elevation, o.distance);
    for (int a = 0; a < 3; ++a) c.eye[a] += o.pan[a], c.target[a] += o.pan[a];
    return o.ortho ? orthographicCamera(c) : c;
}

// The camera's right and up vectors (voxel units per unit).
void cameraAxes(const Camera& c, std::array<double, 3>& right, std::array<double, 3>& up) {
    std::array<double, 3> f{c.target[0] - c.eye[0], c.target[1] - c.eye[1], c.target[2] - c.eye[2]};
    const double lf = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (double& v : f) v /= lf;
    right = {f[1] * c.up[2] - f[2] * c.up[1], f[2] * c.up[0] - f[0] * c.up[2], f[0] * c.up[1] - f[1] * c.up[0]};
    const double lr = std::sqrt(right[0] * right[0] + right[1] * right[1] + right[2] * right[2]);
    for (double& v : right) v /= lr;
    up = {right[1] * f[2] - right[2] * f[1], right[2] * f[0] - right[0] * f[2], right[0] * f[1] - right[1] * f[0]};
}

std::pair<uint32_t, uint32_t> parseWindowSize(const std::string& s) {
    unsigned w = 0, h = 0;
    char x = 0;
    if (std::sscanf(s.c_str(), "%u%c%u", &w, &x, &h) != 3 || x != 'x' || w == 0 || h == 0 || w > 16384 || h > 16384)
        fail("--size must be WIDTHxHEIGHT (got '" + s + "')");
    return {w, h};
}

struct Viewer {
    ViewArgs args;
    QuadStack qs;
    std::optional<QuadStackRenderer> mips;  // owns the mipmaps when the file has none
    AttributeTable attributes;
    RenderSettings settings;
    std::vector<PanelUnit> units;
    Orbit orbit;
    double frameMs = 0;
    bool dragging = false, panning = false;
    double lastX = 0, lastY = 0;
    unsigned screenshots = 0;
};

void openInput(Viewer& v) {
    const ViewArgs& a = v.args;
    if (extensionOf(a.file) == ".qs") {
        if (!std::filesystem::exists(a.file)) fail("input '" + a.file + "' does not exist");
        v.qs = openQuadStack(a.file);
        v.attributes = v.qs.attributes();
    } else {
        VolumeInput vi = openVolume(a.file, a.raw, a.vdb);
        if (vi.sidecar) v.attributes = vi.sidecar->attributes;
        const Volume vol = unwrap(readAll(*vi.source));
        BuildOptions o;
        o.threads = a.threads;
        v.qs = unwrap(buildQuadStack(vol, o));
        if (v.attributes.empty()) v.attributes = v.qs.attributes();
    }
    v.mips.emplace(unwrap(QuadStackRenderer::create(v.qs, a.threads)));
    for (uint32_t value : v.qs.sections().palette) {
        if (v.qs.nodata() && *v.qs.nodata() == value) continue;
        const AttributeInfo* info = v.attributes.find(value);
        v.units.push_back({value, info && !info->name.empty() ? info->name : "value " + std::to_string(value)});
    }
}

void saveScreenshot(Viewer& v, gl::RayCaster& caster, const std::string& path) {
    Image img;
    check(caster.readback(img));
    check(convert::writeImage(path, img));
    std::printf("wrote %s: %ux%u %s\n", path.c_str(), img.width, img.height, renderModeName(v.settings.mode));
}

void panel(Viewer& v) {
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(320, 0), ImGuiCond_FirstUseEver);
    ImGui::Begin("QuadStack");
    const Dims& d = v.qs.dims();
    ImGui::Text("%ux%ux%u, %zu units", d.w, d.h, d.d, v.units.size());
    ImGui::Text("%.1f ms/frame (%ux%u)", v.frameMs, v.settings.width, v.settings.height);
    int mode = v.settings.mode == RenderMode::kSurface ? 0 : 1;
    ImGui::RadioButton("surface", &mode, 0);
    ImGui::SameLine();
    ImGui::RadioButton("composite", &mode, 1);
    v.settings.mode = mode == 0 ? RenderMode::kSurface : RenderMode::kComposite;
    ImGui::Checkbox("orthographic", &v.orbit.ortho);
    ImGui::Separator();
    for (const PanelUnit& u : v.units) {
        TfEntry e = v.settings.tf.lookup(u.value);
        ImGui::PushID(int(u.value));
        ImGui::ColorButton("##colour", ImVec4(e.rgb[0], e.rgb[1], e.rgb[2], 1.0f), ImGuiColorEditFlags_NoTooltip);
        ImGui::SameLine();
        bool changed = ImGui::Checkbox(u.name.c_str(), &e.visible);
        ImGui::SetNextItemWidth(120);
        ImGui::SameLine(200);
        changed |= ImGui::SliderFloat("##opacity", &e.opacity, 0.0f, 1.0f, "%.3f", ImGuiSliderFlags_Logarithmic);
        if (changed) v.settings.tf.set(u.value, e);
        ImGui::PopID();
    }
    ImGui::Separator();
    ImGui::TextUnformatted("drag: orbit, wheel: zoom, right drag: pan, S: screenshot");
    ImGui::End();
}

void onScroll(GLFWwindow* w, double, double dy) {
    auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (ImGui::GetIO().WantCaptureMouse) return;
    v->orbit.distance = std::clamp(v->orbit.distance * std::pow(0.9, dy), 0.05, 20.0);
}

void handleMouse(Viewer& v, GLFWwindow* w) {
    double x, y;
    glfwGetCursorPos(w, &x, &y);
    const bool free = !ImGui::GetIO().WantCaptureMouse;
    const bool left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                       glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    if ((left || right) && !v.dragging && !v.panning && free) v.dragging = left, v.panning = !left && right;
    if (!left) v.dragging = false;
    if (!right) v.panning = false;
    const double dx = x - v.lastX, dy = y - v.lastY;
    if (v.dragging) {
        v.orbit.azimuth -= 0.3 * dx;
        v.orbit.elevation = std::clamp(v.orbit.elevation + 0.3 * dy, -89.0, 89.0);
    } else if (v.panning) {
        const Camera c = cameraOf(v.qs.dims(), v.orbit);
        std::array<double, 3> r, u;
        cameraAxes(c, r, u);
        double dist = 0;
        for (int a = 0; a < 3; ++a) dist += (c.target[a] - c.eye[a]) * (c.target[a] - c.eye[a]);
        const double perPixel = 2.0 * std::sqrt(dist) * std::tan(c.fovY * M_PI / 360.0) / double(v.settings.height);
        for (int a = 0; a < 3; ++a) v.orbit.pan[a] += (-dx * r[a] + dy * u[a]) * perPixel;
    }
    v.lastX = x, v.lastY = y;
}

void run(Viewer& v) {
    const ViewArgs& a = v.args;
    const auto [width, height] = parseWindowSize(a.size);
    v.settings.mode = unwrap(parseRenderMode(a.mode));
    const OrbitParams p = unwrap(standardViewParams(a.view));
    v.orbit.azimuth = p.azimuth, v.orbit.elevation = p.elevation, v.orbit.distance = p.distance;
    if (!a.screenshot.empty() && extensionOf(a.screenshot) != ".png" && extensionOf(a.screenshot) != ".exr")
        fail("--screenshot must name a .png or .exr file (got '" + a.screenshot + "')");
    openInput(v);
    v.orbit.scale = proportionsOf(a.exaggeration, v.qs.georef(), v.qs.dims()).scale();
    v.orbit.ortho = a.ortho;
    v.settings.tf = TransferFunction::fromAttributes(v.attributes, v.qs.nodata());
    v.settings.background = {0.12f, 0.12f, 0.14f, 1.0f};
    if (!a.tf.empty())
        check(convert::applyTransferFunctionFile(a.tf, v.settings.tf, v.settings.background, &v.attributes));
    if (!a.hide.empty()) check(convert::applyHideList(a.hide, v.settings.tf, &v.attributes));
    if (!a.opacity.empty()) check(convert::applyOpacityList(a.opacity, v.settings.tf, &v.attributes));

    const char* display = std::getenv("DISPLAY");
    if (!glfwInit()) {
        const char* d = nullptr;
        glfwGetError(&d);
        fail(std::string("qs view needs a display (DISPLAY=") + (display ? display : "") + "): " + (d ? d : "glfwInit failed"));
    }
    struct Terminate {
        ~Terminate() { glfwTerminate(); }
    } terminate;
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    GLFWwindow* window = glfwCreateWindow(int(width), int(height), ("qs view " + a.file).c_str(), nullptr, nullptr);
    if (!window) {
        const char* d = nullptr;
        glfwGetError(&d);
        fail(std::string("no OpenGL 4.5 core window: ") + (d ? d : "glfwCreateWindow failed"));
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(0);
    glfwSetWindowUserPointer(window, &v);
    check(gl::checkCurrentVersion());

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to the user's files
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 450 core");
    glfwSetScrollCallback(window, onScroll);  // after the backend's, which it chains to

    {
        std::unique_ptr<gl::QuadStackGl> caster = unwrap(gl::QuadStackGl::create(v.qs, v.mips->mipmaps()));
        GLuint fbo = 0;
        glCreateFramebuffers(1, &fbo);
        bool sKey = false;
        for (unsigned frame = 0; !glfwWindowShouldClose(window); ++frame) {
            glfwPollEvents();
            handleMouse(v, window);
            int fw = 0, fh = 0;
            glfwGetFramebufferSize(window, &fw, &fh);
            if (fw > 0 && fh > 0) {
                v.settings.width = uint32_t(fw);
                v.settings.height = uint32_t(fh);
                v.settings.camera = cameraOf(v.qs.dims(), v.orbit);
                const auto t0 = std::chrono::steady_clock::now();
                check(caster->dispatch(v.settings));
                caster->finish();
                v.frameMs = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, caster->colourTexture(), 0);
                // Row 0 of the texture is the top row: flip while blitting.
                glBlitNamedFramebuffer(fbo, 0, 0, 0, fw, fh, 0, fh, fw, 0, GL_COLOR_BUFFER_BIT, GL_NEAREST);
            }
            const bool pressed = glfwGetKey(window, GLFW_KEY_S) == GLFW_PRESS && !ImGui::GetIO().WantCaptureKeyboard;
            if (pressed && !sKey) {
                const std::string path = a.screenshot.empty() ? "qs-view-" + std::to_string(v.screenshots++) + ".png" : a.screenshot;
                saveScreenshot(v, *caster, path);
            }
            sKey = pressed;
            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            panel(v);
            ImGui::Render();
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            glfwSwapBuffers(window);
            if (a.frames > 0 && frame + 1 >= a.frames) {
                if (!a.screenshot.empty()) saveScreenshot(v, *caster, a.screenshot);
                std::printf("rendered %u frames: %.1f ms/frame (last), %s\n", a.frames, v.frameMs,
                            gl::currentRendererString().c_str());
                break;
            }
        }
        glDeleteFramebuffers(1, &fbo);
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
}

}  // namespace

void registerView(CLI::App& app) {
    auto v = std::make_shared<Viewer>();
    CLI::App* cmd = app.add_subcommand("view", "Interactive viewer (OpenGL 4.5 ray caster, GLFW window, layer panel)");
    cmd->add_option("FILE", v->args.file, "A .qs file, or a volume converted on the fly: raw (+ sidecar), .vdb")->required();
    cmd->add_option("--mode", v->args.mode, "Initial mode: surface or composite")->default_val("surface");
    cmd->add_option("--view", v->args.view, "Initial standard view 0..4")->default_val(0);
    cmd->add_option("--size", v->args.size, "Window size WIDTHxHEIGHT")->default_val("1280x720");
    cmd->add_option("--exaggeration", v->args.exaggeration,
                    "Vertical exaggeration of the model shown with its real proportions (as for qs render): E or auto")
        ->default_val("auto");
    cmd->add_flag("--ortho", v->args.ortho, "Start with an orthographic camera (the panel toggles it)");
    cmd->add_option("--tf", v->args.tf, "Transfer function JSON (as for qs render)");
    cmd->add_option("--hide", v->args.hide, "Hide these units: attribute values or unit names, e.g. 3,5 or Clay,Peat");
    cmd->add_option("--opacity", v->args.opacity, "Opacity per voxel of these values, e.g. 7=0.2");
    cmd->add_option("--frames", v->args.frames, "Render this many frames, then exit (0: run until the window closes)")
        ->default_val(0);
    cmd->add_option("--screenshot", v->args.screenshot,
                    "Where the S key saves the frame (.png or .exr; default qs-view-N.png); with --frames, saved at exit");
    addThreads(cmd, v->args.threads);
    v->args.raw.add(cmd);
    v->args.vdb.add(cmd);
    cmd->callback([v] { run(*v); });
}

}  // namespace qs::cli
