// quadstack._core: frames of the CPU ray caster (qs/render.h) from a Core.
#include "bindings.h"

namespace qspy {

namespace {


struct RenderArgs {
    uint32_t width = 1280, height = 720;
    std::optional<uint32_t> view;
    std::optional<std::array<double, 3>> orbit;  // azimuth, elevation (degrees), distance (fit distances)
    double fov = qs::kDefaultFovY;
    std::string mode = "surface";
    std::vector<uint32_t> hide;
    std::map<uint32_t, float> opacity;
    std::map<uint32_t, std::array<float, 3>> colors;
    std::map<uint32_t, bool> visible;
    std::optional<std::array<uint32_t, 6>> clip;  // x0, y0, z0, x1, y1, z1 (upper bounds exclusive)
    std::array<float, 4> background{0, 0, 0, 0};
    unsigned threads = 0;
    std::optional<double> exaggeration;  // none: auto
    bool ortho = false;
};

// The settings of a frame: the file's transfer function with the overrides applied in the
// order of `qs render` (colours and visibility, then hidden values, then opacities).
qs::RenderSettings renderSettings(const Core& c, const RenderArgs& a) {
    qs::RenderSettings s;
    s.width = a.width, s.height = a.height;
    s.mode = unwrap(qs::parseRenderMode(a.mode));
    s.threads = a.threads;
    s.background = a.background;
    s.tf = qs::TransferFunction::fromAttributes(c.q.attributes(), c.q.nodata());
    for (const auto& [v, rgb] : a.colors) {
        qs::TfEntry e = s.tf.lookup(v);
        e.rgb = rgb;
        s.tf.set(v, e);
    }
    for (const auto& [v, on] : a.visible) {
        qs::TfEntry e = s.tf.lookup(v);
        e.visible = on;
        s.tf.set(v, e);
    }
    for (uint32_t v : a.hide) s.tf.hide(v);
    for (const auto& [v, o] : a.opacity) check(s.tf.setOpacity(v, o));
    if (a.clip) {
        const auto& b = *a.clip;
        s.clip = qs::Box{b[0], b[1], b[2], b[3], b[4], b[5]};
    }
    const qs::Dims& d = c.q.dims();
    if (a.view && a.orbit) fail(qs::ErrorCode::kInvalidArgument, "give view or camera, not both");
    // Real proportions from the georeference's spacing, as qs render --exaggeration.
    const std::array<double, 3> scale = unwrap(qs::proportionsOf(c.q.georef(), d, a.exaggeration)).scale();
    if (a.orbit) {
        const auto& o = *a.orbit;
        if (!(o[1] > -90 && o[1] < 90) || !(o[2] > 0))
            fail(qs::ErrorCode::kInvalidArgument,
                 "camera: the elevation must be in (-90, 90) degrees and the distance positive");
        s.camera = qs::orbitCamera(d, scale, o[0], o[1], o[2], a.fov);
    } else {
        const qs::OrbitParams p = unwrap(qs::standardViewParams(a.view.value_or(0)));
        s.camera = qs::orbitCamera(d, scale, p.azimuth, p.elevation, p.distance, a.fov);
    }
    if (a.ortho) s.camera = qs::orthographicCamera(s.camera);
    check(qs::checkRenderSettings(s, d));
    return s;
}

// Renders a frame: ((h, w, 4) float32 premultiplied RGBA, (h, w) float32 depth).
std::tuple<F32Array, F32Array> render(Core& c, const RenderArgs& a) {
    const qs::RenderSettings s = renderSettings(c, a);
    std::shared_ptr<const RenderCache> cache = c.render;
    if (!cache || cache->snapshot.sections().nodes.data() != c.q.sections().nodes.data() ||
        cache->snapshot.sections().mipmaps.data() != c.q.sections().mipmaps.data()) {
        auto fresh = std::make_shared<RenderCache>();
        fresh->snapshot = c.q;  // shares the sections
        {
            nb::gil_scoped_release release;
            fresh->renderer.emplace(unwrap(qs::QuadStackRenderer::create(fresh->snapshot, a.threads)));
        }
        c.render = cache = std::move(fresh);
    }
    qs::Image img;
    {
        nb::gil_scoped_release release;
        check(cache->renderer->renderInto(s, img));
    }
    const size_t w = img.width, h = img.height;
    return {vectorToNumpy(std::move(img.rgba), {h, w, 4}), vectorToNumpy(std::move(img.depth), {h, w})};
}
}  // namespace

void bindRender(nb::class_<Core>& core) {
    core.def(
            "render",
            [](Core& c, uint32_t width, uint32_t height, std::optional<uint32_t> view,
               std::optional<std::array<double, 3>> camera, double fov, const std::string& mode,
               std::vector<uint32_t> hide, std::map<uint32_t, float> opacity,
               std::map<uint32_t, std::array<float, 3>> colors, std::map<uint32_t, bool> visible,
               std::optional<std::array<uint32_t, 6>> clip, std::array<float, 4> background, unsigned threads,
               std::optional<double> exaggeration, bool ortho) {
                RenderArgs a;
                a.width = width, a.height = height, a.view = view, a.orbit = camera, a.fov = fov, a.mode = mode;
                a.hide = std::move(hide), a.opacity = std::move(opacity), a.colors = std::move(colors);
                a.visible = std::move(visible), a.clip = clip, a.background = background, a.threads = threads;
                a.exaggeration = exaggeration, a.ortho = ortho;
                return render(c, a);
            },
            "width"_a, "height"_a, "view"_a = nb::none(), "camera"_a = nb::none(), "fov"_a = qs::kDefaultFovY,
            "mode"_a = "surface", "hide"_a = std::vector<uint32_t>{}, "opacity"_a = std::map<uint32_t, float>{},
            "colors"_a = std::map<uint32_t, std::array<float, 3>>{}, "visible"_a = std::map<uint32_t, bool>{},
            "clip"_a = nb::none(), "background"_a = std::array<float, 4>{0, 0, 0, 0}, "threads"_a = 0,
            "exaggeration"_a = nb::none(), "ortho"_a = false,
            "Ray casts a frame on the CPU from the sections (qs/render.h): ((h, w, 4) float32 premultiplied RGBA, "
            "(h, w) float32 depth in voxel units, inf where nothing is shown); the GIL is released. exaggeration: the vertical exaggeration of the model shown with its "
            "georeference's spacing (None: auto, 1 without a georeference); ortho: an orthographic camera.");
}

}  // namespace qspy
