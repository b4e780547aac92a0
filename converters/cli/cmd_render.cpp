// qs render FILE -o OUT.png|OUT.exr: direct rendering on the CPU (qs/render.h). A .qs file
// is rendered from its mapped sections; any other volume (raw + sidecar, .vdb, a baseline
// file) is converted on the fly. --repr picks the baselines' ray casters (dense DDA,
// octree, block444) or the Embree B-rep baseline instead, with the same camera, transfer
// function and integration.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>

#include "cli.h"
#include "convert_formats.h"
#include "qs/convert/embree.h"
#include "qs/convert/render_io.h"
#include "qs/bench/median.h"
#include "qs/convert/representation.h"
#include "qs/detail/parallel.h"
#ifdef QS_HAVE_GL
#include "qs/gl/headless.h"  // renderer/ (QS_BUILD_RENDERER)
#endif

namespace qs::cli {

namespace {

struct RenderArgs {
    std::string file, out, size = "1280x720", mode = "surface", backend = "cpu", repr = "quadstack";
    std::string camera, tf, hide, opacity, clip, background;
    std::optional<uint32_t> view;
    double fov = kDefaultFovY;
    unsigned threads = 0, frames = 1;
    RawInputOptions raw;
    VdbOptions vdb;
};

std::vector<double> numberList(const std::string& s, size_t n, const std::string& option, const std::string& form) {
    std::vector<double> v;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');) {
        size_t used = 0;
        double x = 0;
        try {
            x = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != item.size() || !std::isfinite(x)) fail(option + " must be " + form + " (got '" + s + "')");
        v.push_back(x);
    }
    if (v.size() != n) fail(option + " must be " + form + " (got '" + s + "')");
    return v;
}

std::pair<uint32_t, uint32_t> parseSize(const std::string& s) {
    const size_t x = s.find('x');
    uint32_t w = 0, h = 0;
    try {
        size_t a = 0, b = 0;
        if (x != std::string::npos) {
            const unsigned long lw = std::stoul(s.substr(0, x), &a), lh = std::stoul(s.substr(x + 1), &b);
            if (a == x && b == s.size() - x - 1 && lw <= kMaxImageSide && lh <= kMaxImageSide)
                w = uint32_t(lw), h = uint32_t(lh);
        }
    } catch (const std::exception&) {
    }
    if (w == 0 || h == 0)
        fail("--size must be WIDTHxHEIGHT with 1.." + std::to_string(kMaxImageSide) + " pixels per side (got '" + s +
             "')");
    return {w, h};
}

struct Input {
    std::optional<QuadStack> quadstack;  // .qs inputs, mapped
    std::optional<Volume> volume;        // other inputs, or a .qs decoded for a baseline
    VolumeDesc desc;
    AttributeTable attributes;
};

Input openInput(const RenderArgs& a) {
    Input in;
    if (extensionOf(a.file) == ".qs") {
        if (!std::filesystem::exists(a.file)) fail("input '" + a.file + "' does not exist");
        // A file of several variables: --var picks the one drawn (default: the first).
        if (a.raw.variables.size() > 1) fail("render draws one variable: give one --var NAME");
        in.quadstack = openQuadStack(a.file, true, a.raw.variables.empty() ? std::string() : a.raw.variables[0]);
        in.desc = in.quadstack->desc();
        in.attributes = in.quadstack->attributes();
        return in;
    }
    VolumeInput vi = openVolume(a.file, a.raw, a.vdb);
    if (vi.sidecar) in.attributes = vi.sidecar->attributes;
    in.volume = unwrap(readAll(*vi.source));
    in.desc = in.volume->desc();
    return in;
}

const Volume& denseOf(Input& in, unsigned threads) {
    if (!in.volume) in.volume = unwrap(in.quadstack->decode(threads));
    return *in.volume;
}

using bench::median;

void run(RenderArgs& a) {
    // Everything that can be checked without the input first.
    const std::string ext = extensionOf(a.out);
    if (ext != ".png" && ext != ".exr") fail("unsupported image format '" + ext + "' for '" + a.out + "' (expected .png or .exr)");
    const auto [width, height] = parseSize(a.size);
    const RenderMode mode = unwrap(parseRenderMode(a.mode));
#ifdef QS_HAVE_GL
    if (a.backend != "cpu" && a.backend != "gl") fail("unknown backend '" + a.backend + "' (expected cpu or gl)");
#else
    if (a.backend == "gl") fail("--backend gl needs OpenGL: this qs was " QS_GL_ABSENT);
    if (a.backend != "cpu") fail("unknown backend '" + a.backend + "' (this build renders with: cpu)");
#endif
    const bool gpu = a.backend == "gl";
    if (gpu && a.repr != "quadstack" && a.repr != "dense") fail("--backend gl renders --repr quadstack or dense");
    static const std::vector<std::string> kReprs = {"quadstack", "dense", "octree", "gigavoxels", "block444", "embree"};
    if (std::find(kReprs.begin(), kReprs.end(), a.repr) == kReprs.end())
        fail("unknown --repr '" + a.repr + "' (expected quadstack, dense, octree, gigavoxels, block444 or embree)");
    if (a.repr == "embree" && mode != RenderMode::kSurface) fail("--repr embree renders --mode surface only");
#ifndef QS_HAVE_EMBREE
    if (a.repr == "embree") fail("--repr embree needs Embree: this qs was " QS_EMBREE_ABSENT);
#endif
    if (a.view && !a.camera.empty()) fail("give --view or --camera, not both");
    if (a.view && *a.view >= kStandardViewCount)
        fail("--view must be 0.." + std::to_string(kStandardViewCount - 1) + " (got " + std::to_string(*a.view) + ")");
    if (a.frames < 1) fail("--frames must be at least 1");
    std::vector<double> orbit;
    if (!a.camera.empty()) orbit = numberList(a.camera, 3, "--camera", "AZIMUTH,ELEVATION,DISTANCE (degrees, degrees, fit distances)");
    std::optional<Box> clip;
    if (!a.clip.empty()) {
        const auto c = numberList(a.clip, 6, "--clip", "X0,Y0,Z0,X1,Y1,Z1 (voxel indices, upper bounds exclusive)");
        for (double v : c)
            if (v < 0 || v > UINT32_MAX || v != std::floor(v)) fail("--clip takes non-negative integer voxel indices");
        clip = Box{uint32_t(c[0]), uint32_t(c[1]), uint32_t(c[2]), uint32_t(c[3]), uint32_t(c[4]), uint32_t(c[5])};
    }
    std::array<float, 4> background{0, 0, 0, 0};
    if (!a.background.empty()) {
        const auto b = numberList(a.background, 4, "--background", "R,G,B,A in 0..1");
        for (int c = 0; c < 4; ++c) background[c] = float(b[c]);
    }

    Input in = openInput(a);
    const Dims& dims = in.desc.dims;
    RenderSettings s;
    s.width = width;
    s.height = height;
    s.mode = mode;
    s.threads = a.threads;
    s.clip = clip;
    s.tf = TransferFunction::fromAttributes(in.attributes, in.desc.nodata);
    if (!a.tf.empty()) check(convert::applyTransferFunctionFile(a.tf, s.tf, background, &in.attributes));
    if (!a.hide.empty()) check(convert::applyHideList(a.hide, s.tf, &in.attributes));
    if (!a.opacity.empty()) check(convert::applyOpacityList(a.opacity, s.tf, &in.attributes));
    s.background = background;
    if (!orbit.empty()) {
        if (!(orbit[1] > -90 && orbit[1] < 90) || !(orbit[2] > 0))
            fail("--camera: the elevation must be in (-90, 90) degrees and the distance positive");
        s.camera = orbitCamera(dims, orbit[0], orbit[1], orbit[2], a.fov);
    } else {
        const OrbitParams p = unwrap(standardViewParams(a.view.value_or(0)));
        s.camera = orbitCamera(dims, p.azimuth, p.elevation, p.distance, a.fov);
    }
    check(checkRenderSettings(s, dims));

    // One renderer, timed over --frames frames.
    std::function<Image()> frame;
    std::unique_ptr<QuadStackRenderer> qsr;
    std::unique_ptr<convert::Representation> rep;
#ifdef QS_HAVE_EMBREE
    std::unique_ptr<convert::EmbreeScene> scene;
#endif
    uint64_t memory = 0;
    std::string where = "the CPU (" + std::to_string(detail::resolveThreads(a.threads)) + " threads";
    if (a.repr == "quadstack") {
        if (!in.quadstack) {
            BuildOptions o;
            o.threads = a.threads;
            in.quadstack = unwrap(buildQuadStack(*in.volume, o));
        }
        qsr = std::make_unique<QuadStackRenderer>(unwrap(QuadStackRenderer::create(*in.quadstack, a.threads)));
    }
#ifdef QS_HAVE_GL
    std::unique_ptr<gl::HeadlessRenderer> glr;
    if (gpu) {
        glr = a.repr == "quadstack" ? unwrap(gl::HeadlessRenderer::forQuadStack(*in.quadstack, qsr->mipmaps()))
                                    : unwrap(gl::HeadlessRenderer::forDense(denseOf(in, a.threads).view()));
        memory = glr->deviceBytes();
        where = "OpenGL (" + glr->description();
        // Timed to completion on the GPU; read back once after the loop.
        frame = [&] {
            check(glr->renderFrame(s));
            return Image{};
        };
    } else
#endif
    if (a.repr == "quadstack") {
        memory = in.quadstack->coreBytes() + qsr->mipmaps().size();
        frame = [&] { return unwrap(qsr->render(s)); };
#ifdef QS_HAVE_EMBREE
    } else if (a.repr == "embree") {
        scene = unwrap(convert::EmbreeScene::build(denseOf(in, a.threads), s.tf, s.clip, a.threads));
        memory = scene->memoryBytes();
        frame = [&] { return unwrap(scene->render(s)); };
#endif
    } else {
        convert::RepresentationOptions o;
        o.threads = a.threads;
        rep = unwrap(convert::makeRepresentation(a.repr, o));
        check(rep->build(denseOf(in, a.threads)));
        memory = rep->renderMemoryBytes();
        frame = [&] { return unwrap(rep->render(s)).image; };
    }
    std::vector<double> ms;
    Image img;
    for (unsigned i = 0; i < a.frames; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        img = frame();
        ms.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
#ifdef QS_HAVE_GL
    if (glr) check(glr->readback(img));
#endif
    check(convert::writeImage(a.out, img));
    uint64_t shown = 0;
    for (float z : img.depth) shown += std::isfinite(z);
    const double t = median(ms);
    std::printf("wrote %s: %ux%u %s, %s, %s on %s, %s held): %.1f ms/frame%s, %.2f M rays/s, %.1f%% of "
                "pixels show something\n",
                a.out.c_str(), width, height, renderModeName(mode),
                a.camera.empty() ? ("view " + std::to_string(a.view.value_or(0))).c_str() : ("camera " + a.camera).c_str(),
                a.repr.c_str(), where.c_str(), humanBytes(memory).c_str(), t,
                a.frames > 1 ? (" (median of " + std::to_string(a.frames) + ")").c_str() : "",
                double(width) * height / (t * 1e3), 100.0 * double(shown) / double(img.depth.size()));
}

}  // namespace

void registerRender(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "Render a volume to a PNG or OpenEXR image (direct ray casting on the CPU)");
    cmd->add_option("FILE", a->file, "A .qs file (rendered in place), or any volume: raw (+ sidecar), .vdb, baseline file")
        ->required();
    cmd->add_option("-o,--output", a->out, "Output image: .png (8-bit RGBA) or .exr (RGBA half + Z float depth)")->required();
    cmd->add_option("--size", a->size, "Image size WIDTHxHEIGHT in pixels")->default_val("1280x720");
    cmd->add_option("--view", a->view,
                    "Standard view 0..4 (default 0): 0 oblique above, 1 low oblique, 2 steep and close, 3 grazing, "
                    "4 from below");
    cmd->add_option("--camera", a->camera,
                    "AZIMUTH,ELEVATION,DISTANCE: orbit around the volume's centre (degrees from +x towards +y, degrees "
                    "above the xy plane, multiples of the distance at which the volume just fits)");
    cmd->add_option("--fov", a->fov, "Vertical field of view (degrees)")->default_val(kDefaultFovY);
    cmd->add_option("--mode", a->mode, "surface (first shown voxel, shaded) or composite (front-to-back, translucent)")
        ->default_val("surface");
    cmd->add_option("--backend", a->backend, "Where to render: cpu, or gl (OpenGL 4.5 compute shaders, headless through EGL or an X display; --repr quadstack or dense)")->default_val("cpu");
    cmd->add_option("--repr", a->repr,
                    "Ray caster: quadstack (default, on the QuadStack), dense (3D DDA), octree, gigavoxels, block444 (the "
                    "baselines, built from the volume), embree (B-rep baseline, surface mode)")
        ->default_val("quadstack");
    cmd->add_option("--tf", a->tf,
                    "Transfer function JSON: {\"background\": [r,g,b,a], \"attributes\": [{\"value\": V, \"color\": "
                    "[r,g,b] or \"#rrggbb\", \"opacity\": O, \"visible\": B}, ...]} over the file's attribute table");
    cmd->add_option("--hide", a->hide, "Hide these units: attribute values or unit names, e.g. 3,5 or Clay,Peat");
    cmd->add_option("--opacity", a->opacity, "Opacity per voxel of path length of these units (values or names), e.g. 7=0.2,Clay=1");
    cmd->add_option("--clip", a->clip, "Clip box X0,Y0,Z0,X1,Y1,Z1 (voxel indices, upper bounds exclusive)");
    cmd->add_option("--background", a->background, "Background R,G,B,A in 0..1 (default 0,0,0,0: transparent)");
    cmd->add_option("--frames", a->frames, "Render this many frames and report the median time")->default_val(1);
    addThreads(cmd, a->threads);
    a->raw.add(cmd);
    a->vdb.add(cmd);
    cmd->callback([a] { run(*a); });
}

}  // namespace qs::cli
