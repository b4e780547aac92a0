// Direct rendering: transfer functions, cameras and the standard views, settings checks
// (qs/render.h defines the image formation).
#include <algorithm>
#include <cmath>
#include <string>

#include "qs/render.h"

namespace qs {

const char* renderModeName(RenderMode mode) { return mode == RenderMode::kSurface ? "surface" : "composite"; }

Expected<RenderMode> parseRenderMode(const std::string& name) {
    if (name == "surface") return RenderMode::kSurface;
    if (name == "composite") return RenderMode::kComposite;
    return Status(ErrorCode::kInvalidArgument, "unknown render mode '" + name + "' (expected surface or composite)");
}

Camera orbitCamera(const Dims& dims, double azimuth, double elevation, double distance, double fovY) {
    return orbitCamera(dims, {1, 1, 1}, azimuth, elevation, distance, fovY);
}

Camera orbitCamera(const Dims& dims, const std::array<double, 3>& scale, double azimuth, double elevation,
                   double distance, double fovY) {
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    const std::array<double, 3> c{dims.w * scale[0] / 2.0, dims.h * scale[1] / 2.0, dims.d * scale[2] / 2.0};
    const double radius = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    const double fit = radius / std::sin(fovY * kDeg / 2.0);
    const double dist = distance * fit;
    const double ce = std::cos(elevation * kDeg);
    Camera cam;
    cam.target = c;
    cam.eye = {c[0] + dist * ce * std::cos(azimuth * kDeg), c[1] + dist * ce * std::sin(azimuth * kDeg),
               c[2] + dist * std::sin(elevation * kDeg)};
    cam.up = {0, 0, 1};
    cam.fovY = fovY;
    cam.scale = scale;
    return cam;
}

std::array<double, 3> proportionalScale(const std::array<double, 3>& spacing, double exaggeration) {
    return {1.0, spacing[1] / spacing[0], exaggeration * spacing[2] / spacing[0]};
}

double niceBelow(double x) {
    double p = std::pow(10.0, std::floor(std::log10(x)));
    const double x1 = x * (1 + 1e-9);
    if (p > x1) p /= 10;
    if (p * 10 <= x1) p *= 10;
    const double m = x1 / p;
    return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

double autoExaggeration(const Dims& d, const std::array<double, 3>& spacing) {
    const double height = d.d * spacing[2], across = std::max(d.w * spacing[0], d.h * spacing[1]);
    return niceBelow(across / (2 * height));
}

Expected<Proportions> proportionsOf(const std::optional<Georeference>& g, const Dims& dims,
                                    std::optional<double> exaggeration) {
    Proportions p;
    if (g) {
        p.spacing = voxelSpacing(*g);
        p.unit = g->linearUnit;
        for (double v : p.spacing)
            if (!(v > 0 && std::isfinite(v)))
                return Status(ErrorCode::kInvalidArgument, "the georeference's voxel spacing is not positive");
    }
    p.automatic = !exaggeration;
    p.exaggeration = exaggeration ? *exaggeration : g ? autoExaggeration(dims, p.spacing) : 1.0;
    if (!(p.exaggeration > 0 && std::isfinite(p.exaggeration)))
        return Status(ErrorCode::kInvalidArgument, "the exaggeration must be auto or a finite positive number (got " +
                                                       std::to_string(p.exaggeration) + ")");
    return p;
}

Camera orthographicCamera(const Camera& c) {
    if (c.orthographic()) return c;
    Camera o = c;
    const double dx = c.target[0] - c.eye[0], dy = c.target[1] - c.eye[1], dz = c.target[2] - c.eye[2];
    o.orthoHeight = 2.0 * std::sqrt(dx * dx + dy * dy + dz * dz) * std::tan(c.fovY * 3.14159265358979323846 / 360.0);
    return o;
}

Expected<OrbitParams> standardViewParams(uint32_t view) {
    static constexpr OrbitParams kViews[kStandardViewCount] = {
        {35, 30, 1.0}, {125, 18, 0.9}, {215, 55, 0.6}, {300, 8, 1.0}, {60, -35, 1.0}};
    if (view >= kStandardViewCount)
        return Status(ErrorCode::kOutOfRange, "view " + std::to_string(view) + " does not exist (standard views 0.." +
                                                  std::to_string(kStandardViewCount - 1) + ")");
    return kViews[view];
}

Expected<Camera> standardView(const Dims& dims, uint32_t view) {
    QS_ASSIGN_OR_RETURN(OrbitParams p, standardViewParams(view));
    return orbitCamera(dims, p.azimuth, p.elevation, p.distance);
}

// --- Transfer function -------------------------------------------------------------

TransferFunction TransferFunction::fromAttributes(const AttributeTable& table, std::optional<uint32_t> nodata) {
    TransferFunction tf;
    tf.mNodata = nodata;
    for (const AttributeInfo& a : table.entries()) {
        TfEntry e;
        for (int c = 0; c < 3; ++c) e.rgb[c] = float(a.rgba[c]) / 255.0f;
        e.opacity = kDefaultOpacity * float(a.rgba[3]) / 255.0f;
        e.visible = a.rgba[3] > 0;
        tf.set(a.value, e);
    }
    return tf;
}

TfEntry TransferFunction::lookup(uint32_t value) const {
    auto it = std::lower_bound(mEntries.begin(), mEntries.end(), value,
                               [](const std::pair<uint32_t, TfEntry>& e, uint32_t v) { return e.first < v; });
    if (it != mEntries.end() && it->first == value) return it->second;
    TfEntry e;
    const auto c = defaultAttributeColour(value);
    for (int i = 0; i < 3; ++i) e.rgb[i] = float(c[i]) / 255.0f;
    e.visible = !(mNodata && *mNodata == value);
    return e;
}

void TransferFunction::set(uint32_t value, const TfEntry& entry) {
    auto it = std::lower_bound(mEntries.begin(), mEntries.end(), value,
                               [](const std::pair<uint32_t, TfEntry>& e, uint32_t v) { return e.first < v; });
    if (it != mEntries.end() && it->first == value)
        it->second = entry;
    else
        mEntries.insert(it, {value, entry});
}

void TransferFunction::hide(uint32_t value) {
    TfEntry e = lookup(value);
    e.visible = false;
    set(value, e);
}

Status TransferFunction::setOpacity(uint32_t value, float opacity) {
    if (!(opacity >= 0.0f && opacity <= 1.0f))
        return {ErrorCode::kInvalidArgument,
                "opacity of value " + std::to_string(value) + " must be in [0, 1], got " + std::to_string(opacity)};
    TfEntry e = lookup(value);
    e.opacity = opacity;
    set(value, e);
    return Status::ok();
}

// --- Settings -----------------------------------------------------------------------

namespace {

Status invalid(const std::string& m) { return {ErrorCode::kInvalidArgument, "render settings: " + m}; }

bool finite3(const std::array<double, 3>& v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace

Status checkRenderSettings(const RenderSettings& s, const Dims& dims) {
    if (s.width < 1 || s.height < 1 || s.width > kMaxImageSide || s.height > kMaxImageSide)
        return invalid("image size " + std::to_string(s.width) + "x" + std::to_string(s.height) + " is not within 1.." +
                       std::to_string(kMaxImageSide) + " per side");
    const Camera& c = s.camera;
    if (!finite3(c.eye) || !finite3(c.target) || !finite3(c.up)) return invalid("camera coordinates are not finite");
    for (double v : c.scale)
        if (!(std::isfinite(v) && v > 0.0)) return invalid("camera scale components must be finite and positive");
    if (!(c.fovY > 0.0 && c.fovY < 180.0)) return invalid("fovY " + std::to_string(c.fovY) + " is not in (0, 180) degrees");
    if (!(std::isfinite(c.orthoHeight) && c.orthoHeight >= 0.0))
        return invalid("orthoHeight " + std::to_string(c.orthoHeight) + " is not finite and >= 0 (0: perspective)");
    const std::array<double, 3> f{c.target[0] - c.eye[0], c.target[1] - c.eye[1], c.target[2] - c.eye[2]};
    const double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    const double ul = std::sqrt(c.up[0] * c.up[0] + c.up[1] * c.up[1] + c.up[2] * c.up[2]);
    if (!(fl > 0.0)) return invalid("the camera's eye and target coincide");
    const std::array<double, 3> x{f[1] * c.up[2] - f[2] * c.up[1], f[2] * c.up[0] - f[0] * c.up[2],
                                  f[0] * c.up[1] - f[1] * c.up[0]};
    if (!(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) > 1e-9 * fl * ul))
        return invalid("the camera's up vector is parallel to its view direction");
    if (s.clip) {
        const Box& b = *s.clip;
        if (b.x0 >= b.x1 || b.y0 >= b.y1 || b.z0 >= b.z1 || b.x1 > dims.w || b.y1 > dims.h || b.z1 > dims.d)
            return invalid("clip box [" + std::to_string(b.x0) + "," + std::to_string(b.x1) + ")x[" +
                           std::to_string(b.y0) + "," + std::to_string(b.y1) + ")x[" + std::to_string(b.z0) + "," +
                           std::to_string(b.z1) + ") is empty or not inside the volume " + std::to_string(dims.w) +
                           "x" + std::to_string(dims.h) + "x" + std::to_string(dims.d));
    }
    for (float v : s.background)
        if (!(v >= 0.0f && v <= 1.0f)) return invalid("background components must be in [0, 1]");
    for (const auto& [value, e] : s.tf.entries()) {
        if (!(e.opacity >= 0.0f && e.opacity <= 1.0f))
            return invalid("opacity of value " + std::to_string(value) + " is not in [0, 1]");
        for (float v : e.rgb)
            if (!(v >= 0.0f && v <= 1.0f)) return invalid("colour of value " + std::to_string(value) + " is not in [0, 1]");
    }
    return Status::ok();
}

}  // namespace qs
