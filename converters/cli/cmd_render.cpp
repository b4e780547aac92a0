// qs render FILE -o OUT.png|OUT.exr: direct rendering on the CPU (qs/render.h). A .qs file
// is rendered from its mapped sections; any other volume (raw + sidecar, .vdb, a baseline
// file) is converted on the fly. --repr picks the baselines' ray casters (dense DDA,
// octree, block444) or the Embree B-rep baseline instead, with the same camera, transfer
// function and integration.
//
// Proportions: the model is shown in display space, voxel coordinates times the scale
// (1, dy / dx, E · dz / dx) of its georeference's spacing (dx, dy, dz) and a vertical
// exaggeration E (--exaggeration; unit spacing without a georeference); the camera
// carries that scale and the ray casters keep working in voxel space (qs/render.h
// "Camera"). --eye / --target and --clip-world take CRS coordinates. --legend and
// --scale-bar draw beside the image (qs/convert/overlay.h, feature TEXT).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>
#include <tuple>

#include "cli.h"
#include "convert_formats.h"
#include "qs/convert/embree.h"
#ifdef QS_HAVE_TEXT
#include "qs/convert/overlay.h"
#endif
#include "qs/convert/render_io.h"
#include "qs/bench/median.h"
#include "qs/convert/representation.h"
#include "qs/detail/parallel.h"
#include "world.h"
#ifdef QS_HAVE_GL
#include "qs/gl/headless.h"  // renderer/ (QS_BUILD_RENDERER)
#endif

namespace qs::cli {

namespace {

struct RenderArgs {
    std::string file, out, size = "1280x720", mode = "surface", backend = "cpu", repr = "quadstack";
    std::string camera, tf, hide, opacity, clip, background;
    std::string exaggeration = "auto", eye, target, clipWorld;
    std::optional<uint32_t> view;
    double fov = kDefaultFovY;
    unsigned threads = 0, frames = 1;
    double decodeMb = double(RendererOptions{}.decodedBytes) / (1 << 20);
    bool noShownExtent = false;
    bool legend = false, scaleBar = false, json = false, ortho = false;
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

// The .qs input with a georeference, for the options that take CRS coordinates.
const QuadStack& georeferenced(const Input& in, const std::string& option) {
    if (!in.quadstack) fail(option + " takes CRS coordinates: it needs a .qs file with a georeference");
    requireGeoref(*in.quadstack);
    return *in.quadstack;
}

// A camera at world point `eye` looking at world point `target` (CRS coordinates), up
// the vertical (+y of the model when looking straight down or up).
Camera worldCamera(const QuadStack& q, const std::vector<double>& eye, const std::vector<double>& target,
                   const std::array<double, 3>& scale, double fovY) {
    auto display = [&](const std::vector<double>& p) {
        const Vec3 v = unwrap(crsToVoxel(*q.georef(), {p[0], p[1], p[2]}));
        return std::array<double, 3>{v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]};
    };
    Camera c;
    c.eye = display(eye);
    c.target = display(target);
    c.fovY = fovY;
    c.scale = scale;
    const double fx = c.target[0] - c.eye[0], fy = c.target[1] - c.eye[1], fz = c.target[2] - c.eye[2];
    if (std::hypot(fx, fy) <= 1e-9 * std::abs(fz)) c.up = {0, 1, 0};
    return c;
}

// The scale bar: a nice length (at most a third of the image width) in the plane through
// the target facing the camera (an orthographic view: anywhere), where one display unit
// is spacing[0] CRS units.
struct ScaleBar {
    double length = 0, pixels = 0;
    std::string label;
};
ScaleBar scaleBarOf(const Camera& c, uint32_t width, uint32_t height, const Proportions& p) {
    const double dist = std::hypot(c.target[0] - c.eye[0], c.target[1] - c.eye[1], c.target[2] - c.eye[2]);
    const double viewHeight =
        c.orthographic() ? c.orthoHeight : 2.0 * dist * std::tan(c.fovY * 3.14159265358979323846 / 360.0);
    const double pixelsPerUnit = height / viewHeight / p.spacing[0];
    ScaleBar b;
    b.length = niceBelow(width / 3.0 / pixelsPerUnit);
    b.pixels = b.length * pixelsPerUnit;
    std::string unit = p.unit.empty() ? "voxels" : p.unit;
    double shown = b.length;
    if (unit == "metre" || unit == "meter" || unit == "m") {
        unit = b.length >= 1000 ? "km" : "m";
        if (b.length >= 1000) shown /= 1000;
    } else if (unit == "foot" || unit == "US survey foot") {
        unit = "ft";
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g %s", shown, unit.c_str());
    b.label = buf;
    return b;
}

// The units a legend lists: the values the variable holds (a .qs file's palette, else
// every voxel), in increasing order, those the transfer function shows.
std::vector<uint32_t> shownValues(const Input& in, const TransferFunction& tf) {
    std::vector<uint32_t> values;
    if (in.quadstack) {
        const auto pal = in.quadstack->sections().palette;
        values.assign(pal.begin(), pal.end());
    } else {
        // the distinct values, without a copy of the volume: runs along x are long
        const VolumeView v = in.volume->view();
        std::set<uint32_t> seen;
        for (uint64_t i = 0; i < v.desc().dims.voxels(); ++i)
            if (const uint32_t value = v.at(i); i == 0 || value != v.at(i - 1)) seen.insert(value);
        values.assign(seen.begin(), seen.end());
    }
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    std::erase_if(values, [&](uint32_t v) { return !tf.lookup(v).shown(); });
    return values;
}

// The first and last rows and columns of the image that show something (null when none).
nlohmann::json shownSpan(const Image& img) {
    int64_t r0 = -1, r1 = -1, c0 = int64_t(img.width), c1 = -1;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x)
            if (std::isfinite(img.depthAt(x, y))) {
                if (r0 < 0) r0 = y;
                r1 = y;
                c0 = std::min<int64_t>(c0, x);
                c1 = std::max<int64_t>(c1, x);
            }
    if (r0 < 0) return nullptr;
    return {{"rows", {r0, r1}}, {"columns", {c0, c1}}};
}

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
    if (a.eye.empty() != a.target.empty()) fail("--eye and --target go together");
    if (!a.eye.empty() && (a.view || !a.camera.empty())) fail("give --view, --camera or --eye/--target, not several");
    if (!a.clip.empty() && !a.clipWorld.empty()) fail("give --clip or --clip-world, not both");
    const bool overlay = a.legend || a.scaleBar;
#ifdef QS_HAVE_TEXT
    if (overlay && ext != ".png") fail("--legend and --scale-bar draw beside a PNG image (the output is '" + ext + "')");
#else
    if (overlay)
        fail(std::string("qs render ") + (a.legend ? "--legend" : "--scale-bar") +
             " needs the TEXT feature; this qs was " QS_TEXT_ABSENT);
#endif
    std::vector<double> eye, target, clipWorld;
    if (!a.eye.empty()) {
        eye = numberList(a.eye, 3, "--eye", "X,Y,Z (CRS coordinates)");
        target = numberList(a.target, 3, "--target", "X,Y,Z (CRS coordinates)");
    }
    if (!a.clipWorld.empty())
        clipWorld = numberList(a.clipWorld, 6, "--clip-world", "X0,Y0,Z0,X1,Y1,Z1 (CRS coordinates of opposite corners)");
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
    const std::optional<Georeference> noGeoref;
    const Proportions prop = proportionsOf(a.exaggeration, in.quadstack ? in.quadstack->georef() : noGeoref, dims);
    if (!clipWorld.empty())
        clip = worldBoxToVoxels(georeferenced(in, "--clip-world"), {clipWorld[0], clipWorld[1], clipWorld[2],
                                                                    clipWorld[3], clipWorld[4], clipWorld[5]},
                                "--clip-world");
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
        s.camera = orbitCamera(dims, prop.scale(), orbit[0], orbit[1], orbit[2], a.fov);
    } else if (!eye.empty()) {
        s.camera = worldCamera(georeferenced(in, "--eye"), eye, target, prop.scale(), a.fov);
    } else {
        const OrbitParams p = unwrap(standardViewParams(a.view.value_or(0)));
        s.camera = orbitCamera(dims, prop.scale(), p.azimuth, p.elevation, p.distance, a.fov);
    }
    if (a.ortho) s.camera = orthographicCamera(s.camera);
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
        RendererOptions ro;
        ro.threads = a.threads;
        ro.decodedBytes = uint64_t(a.decodeMb * (1 << 20));
        if (a.noShownExtent) ro.shownExtentBytes = 0;
        qsr = std::make_unique<QuadStackRenderer>(unwrap(QuadStackRenderer::create(*in.quadstack, ro)));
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
        memory = in.quadstack->coreBytes() + qsr->mipmaps().size() - qsr->ownedMipmapBytes() + qsr->ownedBytes();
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
    uint64_t shown = 0;
    for (float z : img.depth) shown += std::isfinite(z);
    nlohmann::json report = {{"output", a.out},
                             {"render", {{"width", width}, {"height", height}}},
                             {"mode", renderModeName(mode)},
                             {"repr", a.repr},
                             {"backend", a.backend},
                             {"exaggeration", prop.exaggeration},
                             {"exaggeration_auto", prop.automatic},
                             {"spacing", prop.spacing},
                             {"scale", s.camera.scale},
                             {"camera", {{"eye", s.camera.eye}, {"target", s.camera.target}, {"up", s.camera.up},
                                         {"fov", s.camera.fovY}, {"space", "display"},
                                         {"projection", s.camera.orthographic() ? "orthographic" : "perspective"},
                                         {"ortho_height", s.camera.orthoHeight}}},
                             {"shown", shownSpan(img)},
                             {"shown_fraction", double(shown) / double(img.depth.size())}};
    if (s.clip) report["clip"] = {s.clip->x0, s.clip->y0, s.clip->z0, s.clip->x1, s.clip->y1, s.clip->z1};
#ifdef QS_HAVE_TEXT
    if (overlay) {
        convert::OverlaySpec spec;
        nlohmann::json legend = nlohmann::json::array();
        if (a.legend)
            for (uint32_t v : shownValues(in, s.tf)) {
                const AttributeInfo* info = in.attributes.find(v);
                const std::string name = info && !info->name.empty() ? info->name : "value " + std::to_string(v);
                spec.legend.push_back({v, name, s.tf.lookup(v).rgb});
            }
        std::optional<ScaleBar> bar;
        if (a.scaleBar) {
            bar = scaleBarOf(s.camera, width, height, prop);
            spec.scaleBar = convert::ScaleBarSpec{bar->pixels, bar->label,
                                                  s.camera.orthographic() ? "orthographic view" : "at the target's depth"};
        }
        convert::OverlayReport drawn;
        img = unwrap(convert::drawOverlay(img, spec, &drawn));
        auto rect = [](const convert::PixelRect& r) { return nlohmann::json{r.x, r.y, r.w, r.h}; };
        for (size_t i = 0; i < spec.legend.size(); ++i)
            legend.push_back({{"value", spec.legend[i].value}, {"name", spec.legend[i].name},
                              {"rgb", spec.legend[i].rgb}, {"swatch", rect(drawn.swatches[i])}});
        if (a.legend) report["legend"] = legend;
        if (bar)
            report["scale_bar"] = {{"length", bar->length}, {"unit", prop.unit.empty() ? "voxel" : prop.unit},
                                   {"label", bar->label}, {"pixels", bar->pixels},
                                   {"at", s.camera.orthographic() ? "everywhere" : "target depth"},
                                   {"bar", rect(*drawn.bar)}};
    }
#endif
    report["width"] = img.width;
    report["height"] = img.height;
    check(convert::writeImage(a.out, img));
    const double t = median(ms);
    report["ms_per_frame"] = t;
    if (a.json) {
        std::cout << report.dump(2) << "\n";
        return;
    }
    char exaggeration[64];
    std::snprintf(exaggeration, sizeof exaggeration, "%g%s", prop.exaggeration, prop.automatic ? " (auto)" : "");
    const std::string camera = !a.camera.empty() ? "camera " + a.camera
                               : !a.eye.empty()  ? "eye " + a.eye + " target " + a.target
                                                 : "view " + std::to_string(a.view.value_or(0));
    std::printf("wrote %s: %ux%u %s, %s, %s on %s, %s held): %.1f ms/frame%s, %.2f M rays/s, %.1f%% of "
                "pixels show something; vertical exaggeration %s\n",
                a.out.c_str(), width, height, renderModeName(mode), camera.c_str(), a.repr.c_str(), where.c_str(),
                humanBytes(memory).c_str(), t, a.frames > 1 ? (" (median of " + std::to_string(a.frames) + ")").c_str() : "",
                double(width) * height / (t * 1e3), 100.0 * double(shown) / double(width * height), exaggeration);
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
    cmd->add_flag("--ortho", a->ortho,
                  "Orthographic projection: parallel rays; the plane through the target is framed as the perspective "
                  "camera (--view, --camera or --eye/--target, --fov) frames it, and the scale bar holds everywhere");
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
    cmd->add_option("--exaggeration", a->exaggeration,
                    "Vertical exaggeration of the model shown with its real proportions (the georeference's spacing; "
                    "unit spacing without one): a number, or auto (with a georeference the largest 1, 2, 5 x 10^k "
                    "showing the height at most half the larger horizontal extent; without one 1)")
        ->default_val("auto");
    // Proportions and world coordinates (CRS units), and what is drawn beside the image.
    const std::tuple<const char*, std::string*, const char*> world[] = {
        {"--clip-world", &a->clipWorld, "Clip box X0,Y0,Z0,X1,Y1,Z1 in the file's CRS (opposite corners): the voxels it covers"},
        {"--eye", &a->eye, "Camera position X,Y,Z in the file's CRS (with --target)"},
        {"--target", &a->target, "Point looked at X,Y,Z in the file's CRS (with --eye)"}};
    for (const auto& [name, value, help] : world) cmd->add_option(name, *value, help);
    const std::tuple<const char*, bool*, const char*> flags[] = {
        {"--legend", &a->legend, "Draw a legend beside the image: the units the variable holds that are shown (name, colour)"},
        {"--scale-bar", &a->scaleBar,
         "Draw a scale bar below the image, in the CRS's horizontal unit (voxels without a georeference), true at the "
         "target's depth (with --ortho: everywhere)"},
        {"--json", &a->json,
         "Print JSON: {output, width, height, render, exaggeration, scale, camera, shown, legend, scale_bar, ...}"}};
    for (const auto& [name, flag, help] : flags) cmd->add_flag(name, *flag, help);
    cmd->add_option("--background", a->background, "Background R,G,B,A in 0..1 (default 0,0,0,0: transparent)");
    cmd->add_option("--frames", a->frames, "Render this many frames and report the median time")->default_val(1);
    cmd->add_option("--decode-mb", a->decodeMb,
                    "--repr quadstack on the CPU: memory (MiB) the renderer may spend on decoded copies of the "
                    "heightfields and bricks (one load per height or voxel; the image is the same); 0: none")
        ->default_val(a->decodeMb)
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--no-shown-extent", a->noShownExtent,
                  "--repr quadstack on the CPU: do not skip regions and columns by the per-column extent of the shown "
                  "values (built at the first frame; the image is the same)");
    addThreads(cmd, a->threads);
    a->raw.add(cmd);
    a->vdb.add(cmd);
    cmd->callback([a] { run(*a); });
}

}  // namespace qs::cli
