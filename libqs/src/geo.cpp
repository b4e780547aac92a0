// Georeferencing beyond the affine map (docs/ARCHITECTURE.md §6): CRS interpretation
// (EPSG codes natively, WKT through PROJ's parser), and geographic conversions with
// GeographicLib (UTM/UPS, Transverse Mercator, local ENU) or PROJ for other CRSs.
#include "qs/geo.h"
#include "qs/crs.h"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <proj.h>

#include "geo_format.h"

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

namespace qs {

using detail::fmt;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr uint32_t kWgs84Datum = 6326;

// RAII for PROJ objects.
struct PjDeleter {
    void operator()(PJ* p) const {
        if (p) proj_destroy(p);
    }
};
using PjPtr = std::unique_ptr<PJ, PjDeleter>;
struct CtxDeleter {
    void operator()(PJ_CONTEXT* c) const {
        if (c) proj_context_destroy(c);
    }
};
using CtxPtr = std::unique_ptr<PJ_CONTEXT, CtxDeleter>;

// EPSG codes GeographicLib handles without any parsing.
bool describeEpsg(uint32_t code, CrsDescription& d) {
    if (code == 4326) {
        d.kind = CrsKind::kGeographic;
        d.name = "WGS 84";
    } else if ((code >= 32601 && code <= 32660) || (code >= 32701 && code <= 32760)) {
        d.kind = CrsKind::kUtmUps;
        d.zone = int(code % 100);
        d.north = code < 32700;
        d.name = "WGS 84 / UTM zone " + std::to_string(d.zone) + (d.north ? "N" : "S");
    } else if (code == 32661 || code == 32761) {
        d.kind = CrsKind::kUtmUps;
        d.zone = 0;
        d.north = code == 32661;
        d.name = std::string("WGS 84 / UPS ") + (d.north ? "North" : "South");
    } else {
        return false;
    }
    d.backend = "GeographicLib";
    return true;
}

uint32_t idCode(const PJ* obj) {
    const char* auth = proj_get_id_auth_name(obj, 0);
    const char* code = proj_get_id_code(obj, 0);
    if (!auth || !code || std::strcmp(auth, "EPSG") != 0) return 0;
    return uint32_t(std::strtoul(code, nullptr, 10));
}

// WGS 84 by EPSG id, or by the name PROJ gives a datum read from WKT without an ID.
bool isWgs84(const PJ* datum) {
    if (idCode(datum) == kWgs84Datum) return true;
    const char* n = proj_get_name(datum);
    if (!n) return false;
    const std::string name(n);
    return name.rfind("World Geodetic System 1984", 0) == 0 || name == "WGS_1984" || name == "WGS 84";
}

std::string projError(PJ_CONTEXT* ctx) {
    const int e = proj_context_errno(ctx);
    const char* s = e ? proj_context_errno_string(ctx, e) : nullptr;
    return s ? s : "not a coordinate reference system";
}

// A parameter of a conversion as PROJ gives it: value, factor to SI units (radians for
// angles, metres for lengths) and whether it is an angle.
struct ConversionParam {
    double value = 0, factor = 1;
    bool angle = false;
};

// The parameter of a conversion with this EPSG parameter code, if it has one.
bool conversionParam(PJ_CONTEXT* ctx, const PJ* op, const char* epsgCode, ConversionParam& out) {
    const int n = proj_coordoperation_get_param_count(ctx, op);
    for (int i = 0; i < n; ++i) {
        const char *name = nullptr, *auth = nullptr, *code = nullptr, *valueString = nullptr, *unitName = nullptr,
                   *unitAuth = nullptr, *unitCode = nullptr, *unitCategory = nullptr;
        double value = 0, factor = 1;
        if (!proj_coordoperation_get_param(ctx, op, i, &name, &auth, &code, &value, &valueString, &factor, &unitName,
                                           &unitAuth, &unitCode, &unitCategory))
            continue;
        if (code && std::strcmp(code, epsgCode) == 0) {
            out = {value, factor, unitCategory && std::strcmp(unitCategory, "angular") == 0};
            return true;
        }
    }
    return false;
}

// Parameter of a conversion by EPSG parameter code, in degrees (angles) or metres.
bool param(PJ_CONTEXT* ctx, const PJ* op, const char* epsgCode, double& out) {
    ConversionParam p;
    if (!conversionParam(ctx, op, epsgCode, p)) return false;
    out = p.angle ? p.value * p.factor * kDeg : p.value * p.factor;
    return true;
}

// Interprets a PROJ CRS object. Fills d; returns kUnsupported when PROJ itself cannot
// help (checked later, when a transform is built).
Status describePj(PJ_CONTEXT* ctx, PJ* crs, CrsDescription& d) {
    PjPtr horizontal;
    if (proj_get_type(crs) == PJ_TYPE_COMPOUND_CRS) {
        horizontal.reset(proj_crs_get_sub_crs(ctx, crs, 0));
        if (horizontal) crs = horizontal.get();
    }
    const char* name = proj_get_name(crs);
    d.name = name ? name : "unnamed CRS";
    if (describeEpsg(idCode(crs), d)) return Status::ok();
    d.kind = CrsKind::kProj;
    d.backend = "PROJ";
    PjPtr datum(proj_crs_get_datum_forced(ctx, crs));
    const bool wgs84 = datum && isWgs84(datum.get());
    const PJ_TYPE type = proj_get_type(crs);
    if ((type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_GEOGRAPHIC_3D_CRS) && wgs84) {
        d.kind = CrsKind::kGeographic;
        d.backend = "GeographicLib";
        return Status::ok();
    }
    if (type != PJ_TYPE_PROJECTED_CRS || !wgs84) return Status::ok();
    PjPtr op(proj_crs_get_coordoperation(ctx, crs));
    if (!op) return Status::ok();
    const char *mname = nullptr, *mauth = nullptr, *mcode = nullptr;
    if (!proj_coordoperation_get_method_info(ctx, op.get(), &mname, &mauth, &mcode) || !mcode) return Status::ok();
    PjPtr ell(proj_get_ellipsoid(ctx, crs));
    double a = 0, b = 0, invf = 0;
    int computed = 0;
    if (ell && proj_ellipsoid_get_parameters(ctx, ell.get(), &a, &b, &computed, &invf) && a > 0) {
        d.a = a;
        d.f = invf > 0 ? 1.0 / invf : 0.0;
    }
    if (std::strcmp(mcode, "9807") == 0) {  // Transverse Mercator
        if (param(ctx, op.get(), "8801", d.lat0) && param(ctx, op.get(), "8802", d.lon0) &&
            param(ctx, op.get(), "8805", d.k0) && param(ctx, op.get(), "8806", d.falseEasting) &&
            param(ctx, op.get(), "8807", d.falseNorthing)) {
            d.kind = CrsKind::kTransverseMercator;
            d.backend = "GeographicLib";
        }
    } else if (std::strcmp(mcode, "9837") == 0) {  // geographic/topocentric: local ENU
        if (param(ctx, op.get(), "8834", d.lat0) && param(ctx, op.get(), "8835", d.lon0) &&
            param(ctx, op.get(), "8836", d.h0)) {
            d.kind = CrsKind::kLocalEnu;
            d.backend = "GeographicLib";
        }
    }
    return Status::ok();
}

Expected<PjPtr> createCrs(PJ_CONTEXT* ctx, const Georeference& g) {
    if (!g.wkt.empty()) {
        PjPtr crs(proj_create(ctx, g.wkt.c_str()));
        if (!crs || !proj_is_crs(crs.get()))
            return Status(ErrorCode::kParseError, "malformed WKT: " + projError(ctx));
        return crs;
    }
    const std::string code = "EPSG:" + std::to_string(g.epsg);
    PjPtr crs(proj_create(ctx, code.c_str()));
    if (!crs || !proj_is_crs(crs.get()))
        return Status(ErrorCode::kUnsupported, "unknown CRS " + code + " (" + projError(ctx) + ")");
    return crs;
}

CtxPtr newContext() {
    CtxPtr ctx(proj_context_create());
    proj_log_level(ctx.get(), PJ_LOG_NONE);
    return ctx;
}

}  // namespace


Expected<CrsDescription> describeCrs(const Georeference& g) {
    CrsDescription d;
    if (g.epsg == 0 && g.wkt.empty()) return d;
    if (g.wkt.empty() && describeEpsg(g.epsg, d)) return d;
    CtxPtr ctx = newContext();
    QS_ASSIGN_OR_RETURN(PjPtr crs, createCrs(ctx.get(), g));
    QS_RETURN_IF_ERROR(describePj(ctx.get(), crs.get(), d));
    return d;
}

Status checkWkt(const std::string& wkt) {
    Georeference g;
    g.wkt = wkt;
    CtxPtr ctx = newContext();
    auto crs = createCrs(ctx.get(), g);
    return crs ? Status::ok() : crs.status();
}

namespace {

// CF 1.8 Appendix F grid mappings of the EPSG conversion methods, with the EPSG
// parameter behind each CF attribute (two EPSG parameters may feed one CF attribute:
// the standard parallels).
struct CfParam {
    const char* epsg;
    const char* cf;
};
struct CfMethod {
    const char* epsg;
    const char* cf;
    std::vector<CfParam> params;
};
const std::vector<CfMethod>& cfMethods() {
    static const std::vector<CfMethod> methods = {
        {"9807", "transverse_mercator",
         {{"8801", "latitude_of_projection_origin"}, {"8802", "longitude_of_central_meridian"},
          {"8805", "scale_factor_at_central_meridian"}, {"8806", "false_easting"}, {"8807", "false_northing"}}},
        {"9809", "oblique_stereographic",
         {{"8801", "latitude_of_projection_origin"}, {"8802", "longitude_of_projection_origin"},
          {"8805", "scale_factor_at_projection_origin"}, {"8806", "false_easting"}, {"8807", "false_northing"}}},
        {"9802", "lambert_conformal_conic",
         {{"8821", "latitude_of_projection_origin"}, {"8822", "longitude_of_central_meridian"},
          {"8823", "standard_parallel"}, {"8824", "standard_parallel"}, {"8826", "false_easting"},
          {"8827", "false_northing"}}},
        {"9820", "lambert_azimuthal_equal_area",
         {{"8801", "latitude_of_projection_origin"}, {"8802", "longitude_of_projection_origin"},
          {"8806", "false_easting"}, {"8807", "false_northing"}}},
        {"9804", "mercator",
         {{"8802", "longitude_of_projection_origin"}, {"8805", "scale_factor_at_projection_origin"},
          {"8806", "false_easting"}, {"8807", "false_northing"}}},
        {"9810", "polar_stereographic",
         {{"8801", "latitude_of_projection_origin"}, {"8802", "straight_vertical_longitude_from_pole"},
          {"8805", "scale_factor_at_projection_origin"}, {"8806", "false_easting"}, {"8807", "false_northing"}}},
    };
    return methods;
}

// A conversion parameter as CF states it: angles in degrees, lengths in the unit the
// CRS gives them (that of its coordinates), scale factors as they are.
bool cfParam(PJ_CONTEXT* ctx, const PJ* op, const char* epsgCode, double& out) {
    ConversionParam p;
    if (!conversionParam(ctx, op, epsgCode, p)) return false;
    out = p.angle ? p.value * p.factor * kDeg : p.value;
    return true;
}

void addNumber(CrsExport& e, const std::string& name, double v) {
    for (auto& [n, values] : e.cfNumbers)
        if (n == name) {
            values.push_back(v);
            return;
        }
    e.cfNumbers.push_back({name, {v}});
}

void addText(CrsExport& e, const char* name, const char* value) {
    if (value && *value) e.cfText.push_back({name, value});
}

// The ellipsoid, prime meridian and datum of a geodetic or projected CRS as CF attributes.
void addGeodetic(PJ_CONTEXT* ctx, const PJ* crs, CrsExport& e) {
    PjPtr ell(proj_get_ellipsoid(ctx, crs));
    double a = 0, b = 0, invf = 0;
    int computed = 0;
    if (ell && proj_ellipsoid_get_parameters(ctx, ell.get(), &a, &b, &computed, &invf) && a > 0) {
        if (invf > 0) {
            addNumber(e, "semi_major_axis", a);
            addNumber(e, "inverse_flattening", invf);
        } else {
            addNumber(e, "earth_radius", a);
        }
        addText(e, "reference_ellipsoid_name", proj_get_name(ell.get()));
    }
    PjPtr pm(proj_get_prime_meridian(ctx, crs));
    double lon = 0, factor = 1;
    if (pm && proj_prime_meridian_get_parameters(ctx, pm.get(), &lon, &factor, nullptr)) {
        addNumber(e, "longitude_of_prime_meridian", lon * factor * kDeg);
        addText(e, "prime_meridian_name", proj_get_name(pm.get()));
    }
    PjPtr datum(proj_crs_get_datum_forced(ctx, crs));
    if (datum) addText(e, "horizontal_datum_name", proj_get_name(datum.get()));
}

}  // namespace

Expected<CrsExport> exportCrs(const Georeference& g) {
    if (g.epsg == 0 && g.wkt.empty())
        return Status(ErrorCode::kInvalidArgument, "the georeference declares no CRS (no EPSG code, no WKT)");
    CtxPtr ctx = newContext();
    QS_ASSIGN_OR_RETURN(PjPtr crs, createCrs(ctx.get(), g));
    CrsExport e;
    if (const char* n = proj_get_name(crs.get())) e.name = n;
    e.epsg = g.epsg ? g.epsg : idCode(crs.get());
    if (!g.wkt.empty()) {
        e.wkt = g.wkt;
    } else {
        const char* w = proj_as_wkt(ctx.get(), crs.get(), PJ_WKT1_GDAL, nullptr);
        if (!w) w = proj_as_wkt(ctx.get(), crs.get(), PJ_WKT2_2019, nullptr);  // not expressible in WKT1
        if (!w) return Status(ErrorCode::kUnsupported, "PROJ cannot write EPSG:" + std::to_string(g.epsg) + " as WKT");
        e.wkt = w;
    }
    // The grid mapping describes the horizontal CRS (of a compound one, its first part).
    PjPtr horizontal;
    const PJ* h = crs.get();
    if (proj_get_type(h) == PJ_TYPE_COMPOUND_CRS) {
        horizontal.reset(proj_crs_get_sub_crs(ctx.get(), h, 0));
        if (!horizontal) return e;
        h = horizontal.get();
    }
    const PJ_TYPE type = proj_get_type(h);
    if (type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_GEOGRAPHIC_3D_CRS) {
        e.cfGridMappingName = "latitude_longitude";
        addText(e, "geographic_crs_name", proj_get_name(h));
        addGeodetic(ctx.get(), h, e);
        return e;
    }
    if (type != PJ_TYPE_PROJECTED_CRS) return e;
    PjPtr op(proj_crs_get_coordoperation(ctx.get(), h));
    const char *mname = nullptr, *mauth = nullptr, *mcode = nullptr;
    if (!op || !proj_coordoperation_get_method_info(ctx.get(), op.get(), &mname, &mauth, &mcode) || !mcode ||
        !mauth || std::strcmp(mauth, "EPSG") != 0)
        return e;
    for (const CfMethod& m : cfMethods()) {
        if (std::strcmp(m.epsg, mcode) != 0) continue;
        CrsExport withParams = e;
        for (const CfParam& p : m.params) {
            double v = 0;
            if (!cfParam(ctx.get(), op.get(), p.epsg, v)) return e;  // a parameter CF needs is missing
            addNumber(withParams, p.cf, v);
        }
        withParams.cfGridMappingName = m.cf;
        addText(withParams, "projected_crs_name", proj_get_name(h));
        PjPtr base(proj_crs_get_geodetic_crs(ctx.get(), h));
        if (base) addText(withParams, "geographic_crs_name", proj_get_name(base.get()));
        addGeodetic(ctx.get(), h, withParams);
        return withParams;
    }
    return e;
}

struct GeoTransform::Impl {
    CrsDescription crs;
    CtxPtr ctx;
    PjPtr toCrs;  // PROJ: geographic (lon, lat) -> CRS (easting, northing)
    std::unique_ptr<GeographicLib::TransverseMercator> tm;
    double tmNorthingOfOrigin = 0;
    std::unique_ptr<GeographicLib::LocalCartesian> enu;
};

GeoTransform::GeoTransform() : mImpl(std::make_unique<Impl>()) {}
GeoTransform::GeoTransform(GeoTransform&&) noexcept = default;
GeoTransform& GeoTransform::operator=(GeoTransform&&) noexcept = default;
GeoTransform::~GeoTransform() = default;

const CrsDescription& GeoTransform::crs() const { return mImpl->crs; }

Expected<GeoTransform> GeoTransform::create(const Georeference& g) {
    GeoTransform t;
    Impl& m = *t.mImpl;
    QS_ASSIGN_OR_RETURN(m.crs, describeCrs(g));
    try {
        switch (m.crs.kind) {
            case CrsKind::kNone:
                return Status(ErrorCode::kInvalidArgument,
                              "the file declares no CRS (set one with 'qs georef FILE --epsg N' or --wkt)");
            case CrsKind::kTransverseMercator: {
                m.tm = std::make_unique<GeographicLib::TransverseMercator>(m.crs.a, m.crs.f, m.crs.k0);
                double x0, y0;
                m.tm->Forward(m.crs.lon0, m.crs.lat0, m.crs.lon0, x0, y0);
                m.tmNorthingOfOrigin = y0;
                break;
            }
            case CrsKind::kLocalEnu:
                m.enu = std::make_unique<GeographicLib::LocalCartesian>(
                    m.crs.lat0, m.crs.lon0, m.crs.h0, GeographicLib::Geocentric(m.crs.a, m.crs.f));
                break;
            case CrsKind::kProj: {
                m.ctx = newContext();
                QS_ASSIGN_OR_RETURN(PjPtr crs, createCrs(m.ctx.get(), g));
                PjPtr geo(proj_create(m.ctx.get(), "EPSG:4326"));
                PjPtr op(proj_create_crs_to_crs_from_pj(m.ctx.get(), geo.get(), crs.get(), nullptr, nullptr));
                if (op) m.toCrs.reset(proj_normalize_for_visualization(m.ctx.get(), op.get()));
                if (!m.toCrs)
                    return Status(ErrorCode::kUnsupported,
                                  "CRS '" + m.crs.name + "' cannot be converted to or from longitude/latitude (" +
                                      projError(m.ctx.get()) + "); coordinates in the file's own CRS work");
                break;
            }
            default: break;
        }
    } catch (const std::exception& e) {
        return Status(ErrorCode::kInvalidArgument, "CRS '" + m.crs.name + "': " + e.what());
    }
    return t;
}

Expected<Vec3> GeoTransform::fromGeographic(const GeoPoint& p) const {
    const Impl& m = *mImpl;
    if (!(std::abs(p.lat) <= 90) || !std::isfinite(p.lon))
        return Status(ErrorCode::kOutOfRange, "latitude " + fmt(p.lat) + " / longitude " + fmt(p.lon) + " out of range");
    try {
        switch (m.crs.kind) {
            case CrsKind::kGeographic: return Vec3{p.lon, p.lat, p.height};
            case CrsKind::kUtmUps: {
                int zone;
                bool north;
                double x, y;
                GeographicLib::UTMUPS::Forward(p.lat, p.lon, zone, north, x, y, m.crs.zone);
                if (north != m.crs.north) {
                    int zoneOut;
                    GeographicLib::UTMUPS::Transfer(zone, north, x, y, m.crs.zone, m.crs.north, x, y, zoneOut);
                }
                return Vec3{x, y, p.height};
            }
            case CrsKind::kTransverseMercator: {
                double x, y;
                m.tm->Forward(m.crs.lon0, p.lat, p.lon, x, y);
                return Vec3{x + m.crs.falseEasting, y - m.tmNorthingOfOrigin + m.crs.falseNorthing, p.height};
            }
            case CrsKind::kLocalEnu: {
                double x, y, z;
                m.enu->Forward(p.lat, p.lon, p.height, x, y, z);
                return Vec3{x, y, z};
            }
            case CrsKind::kProj: {
                PJ_COORD c = proj_trans(m.toCrs.get(), PJ_FWD, proj_coord(p.lon, p.lat, 0, 0));
                if (!std::isfinite(c.xy.x) || !std::isfinite(c.xy.y))
                    return Status(ErrorCode::kOutOfRange, "PROJ cannot project (" + fmt(p.lon) + ", " + fmt(p.lat) +
                                                              ") into '" + m.crs.name + "'");
                return Vec3{c.xy.x, c.xy.y, p.height};
            }
            case CrsKind::kNone: break;
        }
    } catch (const std::exception& e) {
        return Status(ErrorCode::kOutOfRange, "(" + fmt(p.lon) + ", " + fmt(p.lat) + ") in '" + m.crs.name +
                                                  "': " + e.what());
    }
    return Status(ErrorCode::kInvalidArgument, "no CRS");
}

Expected<GeoPoint> GeoTransform::toGeographic(const Vec3& q) const {
    const Impl& m = *mImpl;
    try {
        switch (m.crs.kind) {
            case CrsKind::kGeographic: return GeoPoint{q[0], q[1], q[2]};
            case CrsKind::kUtmUps: {
                double lat, lon;
                GeographicLib::UTMUPS::Reverse(m.crs.zone, m.crs.north, q[0], q[1], lat, lon);
                return GeoPoint{lon, lat, q[2]};
            }
            case CrsKind::kTransverseMercator: {
                double lat, lon;
                m.tm->Reverse(m.crs.lon0, q[0] - m.crs.falseEasting,
                              q[1] - m.crs.falseNorthing + m.tmNorthingOfOrigin, lat, lon);
                return GeoPoint{lon, lat, q[2]};
            }
            case CrsKind::kLocalEnu: {
                double lat, lon, h;
                m.enu->Reverse(q[0], q[1], q[2], lat, lon, h);
                return GeoPoint{lon, lat, h};
            }
            case CrsKind::kProj: {
                PJ_COORD c = proj_trans(m.toCrs.get(), PJ_INV, proj_coord(q[0], q[1], 0, 0));
                if (!std::isfinite(c.lp.lam) || !std::isfinite(c.lp.phi))
                    return Status(ErrorCode::kOutOfRange, "PROJ cannot unproject (" + fmt(q[0]) + ", " + fmt(q[1]) +
                                                              ") from '" + m.crs.name + "'");
                return GeoPoint{c.lp.lam, c.lp.phi, q[2]};
            }
            case CrsKind::kNone: break;
        }
    } catch (const std::exception& e) {
        return Status(ErrorCode::kOutOfRange, "(" + fmt(q[0]) + ", " + fmt(q[1]) + ") in '" + m.crs.name +
                                                  "': " + e.what());
    }
    return Status(ErrorCode::kInvalidArgument, "no CRS");
}

Expected<std::vector<WorldInterval>> boreholeAt(const QuadStack& q, double x, double y,
                                                std::array<uint32_t, 2>* column) {
    if (!q.georef()) return Status(ErrorCode::kInvalidArgument, "the QuadStack has no georeference");
    const Georeference& g = *q.georef();
    // The column is looked up at the z of the model's bottom face: any elevation works.
    const Vec3 base = voxelToCrs(g, {0, 0, 0});
    QS_ASSIGN_OR_RETURN(Vec3 v, crsToVoxel(g, {x, y, base[2]}));
    const double fi = std::floor(v[0]), fj = std::floor(v[1]);
    if (!(fi >= 0 && fj >= 0 && fi < q.dims().w && fj < q.dims().h))
        return Status(ErrorCode::kOutOfRange,
                      "point (" + fmt(x) + ", " + fmt(y) + ") is outside the model's footprint (it maps to voxel column (" +
                          fmt(v[0]) + ", " + fmt(v[1]) + "), the model has " + std::to_string(q.dims().w) + "x" +
                          std::to_string(q.dims().h) + " columns)");
    const uint32_t i = uint32_t(fi), j = uint32_t(fj);
    if (column) *column = {i, j};
    std::vector<ColumnRun> runs;
    QS_RETURN_IF_ERROR(q.column(i, j, runs));
    std::vector<WorldInterval> out;
    out.reserve(runs.size());
    for (auto it = runs.rbegin(); it != runs.rend(); ++it) {
        const double zt = voxelToCrs(g, {i + 0.5, j + 0.5, double(it->top)})[2];
        const double zb = voxelToCrs(g, {i + 0.5, j + 0.5, double(it->bottom)})[2];
        out.push_back({it->value, zt, zb, std::abs(zt - zb)});
    }
    return out;
}

}  // namespace qs
