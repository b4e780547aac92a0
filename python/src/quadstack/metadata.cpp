// quadstack._core: Attribute (what a voxel value means) and Georeference (voxel -> CRS).
#include "bindings.h"
#include "qs/crs.h"

namespace qspy {

namespace {

qs::VerticalAxis parseVertical(const std::string& s) {
    static constexpr Named<qs::VerticalAxis> kNames[] = {{"up", qs::VerticalAxis::kUp, "elevation"},
                                                         {"down", qs::VerticalAxis::kDown, "depth"}};
    return parseNamed(s, kNames, "vertical");
}

const char* verticalName(qs::VerticalAxis v) { return v == qs::VerticalAxis::kDown ? "down" : "up"; }
nb::dict propertiesDict(const qs::AttributeInfo& a) {
    nb::dict d;
    for (const auto& [k, v] : a.properties) d[nb::cast(k)] = v;
    return d;
}

void setProperties(qs::AttributeInfo& a, const nb::dict& d) {
    a.properties.clear();
    for (auto [k, v] : d) a.properties.emplace_back(nb::cast<std::string>(nb::str(k)), nb::cast<std::string>(nb::str(v)));
}

std::array<double, 16> matrixFrom(const Matrix& m) {
    std::array<double, 16> r;
    std::memcpy(r.data(), m.data(), sizeof r);
    if (r[12] != 0 || r[13] != 0 || r[14] != 0 || r[15] != 1)
        fail(qs::ErrorCode::kInvalidArgument, "voxel_to_crs must be affine: its last row must be (0, 0, 0, 1)");
    return r;
}

F64Array matrixArray(const qs::Georeference& g) {
    std::vector<double> m(g.voxelToCrs.begin(), g.voxelToCrs.end());
    return vectorToNumpy(std::move(m), {4, 4});
}

// Applies fn (a point -> point map) to (N, 3) points, into a new (N, 3) array.
template <typename Fn>
F64Array mapPoints(const Points& pts, Fn&& fn) {
    const uint64_t n = pts.shape(0);
    std::vector<double> out(3 * n);
    const double* p = pts.data();
    {
        nb::gil_scoped_release release;
        for (uint64_t i = 0; i < n; ++i) {
            const qs::Vec3 v = fn(qs::Vec3{p[3 * i], p[3 * i + 1], p[3 * i + 2]});
            std::copy(v.begin(), v.end(), out.begin() + 3 * i);
        }
    }
    return vectorToNumpy(std::move(out), {n, 3});
}

// a == other for objects of the same bound type, false for anything else.
template <typename T>
bool equals(const T& a, nb::handle other) {
    return nb::isinstance<T>(other) && a == nb::cast<const T&>(other);
}

std::string georefRepr(const qs::Georeference& g) {
    std::string s = "Georeference(";
    s += g.epsg ? "epsg=" + std::to_string(g.epsg) : std::string("epsg=None");
    if (!g.wkt.empty()) s += ", wkt=<" + std::to_string(g.wkt.size()) + " chars>";
    const auto& m = g.voxelToCrs;
    char buf[160];
    std::snprintf(buf, sizeof buf, ", origin=(%.12g, %.12g, %.12g)", m[3], m[7], m[11]);
    s += buf;
    s += std::string(", vertical='") + verticalName(g.vertical) + "'";
    if (!g.verticalDatum.empty()) s += ", vertical_datum='" + g.verticalDatum + "'";
    return s + ")";
}

}  // namespace

void bindMetadata(nb::module_& m) {
    nb::class_<qs::AttributeInfo>(m, "Attribute",
                                  "What one voxel value means: a display name (e.g. a stratigraphic unit), an sRGB "
                                  "colour with opacity (0..255 each) and free key/value properties.")
        .def(
            "__init__",
            [](qs::AttributeInfo* a, uint32_t value, std::string name, std::optional<std::array<uint8_t, 4>> rgba,
               std::optional<nb::dict> properties) {
                new (a) qs::AttributeInfo();
                a->value = value;
                a->name = std::move(name);
                a->rgba = rgba ? *rgba : qs::defaultAttributeColour(value);
                if (properties) setProperties(*a, *properties);
            },
            "value"_a, "name"_a = "", "rgba"_a = nb::none(), "properties"_a = nb::none(),
            "An entry for voxel value `value`; rgba defaults to the library's distinct colour for the value.")
        .def_rw("value", &qs::AttributeInfo::value, "The voxel value this entry describes.")
        .def_rw("name", &qs::AttributeInfo::name, "UTF-8 display name.")
        .def_rw("rgba", &qs::AttributeInfo::rgba, "sRGB colour and opacity, 0..255 each.")
        .def_prop_rw("properties", &propertiesDict, &setProperties, "Free key/value properties (str -> str).")
        .def("__eq__", &equals<qs::AttributeInfo>, "other"_a)
        .def("__repr__", [](const qs::AttributeInfo& a) {
            return "Attribute(value=" + std::to_string(a.value) + ", name='" + a.name + "', rgba=(" +
                   std::to_string(a.rgba[0]) + ", " + std::to_string(a.rgba[1]) + ", " + std::to_string(a.rgba[2]) +
                   ", " + std::to_string(a.rgba[3]) + "))";
        });

    nb::class_<qs::Georeference>(
        m, "Georeference",
        "How voxel indices map to a coordinate reference system: the corner of voxel (i, j, k) is at "
        "voxel_to_crs @ (i, j, k, 1) in the CRS (EPSG code and/or WKT, kept verbatim).")
        .def(
            "__init__",
            [](qs::Georeference* g, std::optional<Matrix> m, uint32_t epsg, std::string wkt, const std::string& vertical,
               std::string datum, std::string unit) {
                new (g) qs::Georeference();
                if (m) g->voxelToCrs = matrixFrom(*m);
                g->epsg = epsg;
                g->wkt = std::move(wkt);
                g->vertical = parseVertical(vertical);
                g->verticalDatum = std::move(datum);
                g->linearUnit = std::move(unit);
            },
            "voxel_to_crs"_a = nb::none(), "epsg"_a = 0, "wkt"_a = "", "vertical"_a = "up", "vertical_datum"_a = "",
            "linear_unit"_a = "metre",
            "A georeference from a 4x4 row-major affine matrix (identity when None), an EPSG code (0: none), a WKT "
            "string, the vertical axis ('up': CRS Z is elevation, 'down': depth), the vertical datum and unit.")
        .def_static(
            "from_origin_spacing",
            [](std::array<double, 3> origin, std::array<double, 3> spacing, double rotation, const std::string& vertical,
               uint32_t epsg, std::string wkt, std::string datum) {
                for (double s : spacing)
                    if (!(s > 0)) fail(qs::ErrorCode::kInvalidArgument, "spacing must be positive along every axis");
                qs::Georeference g = qs::Georeference::fromOriginSpacing(origin, spacing, rotation, parseVertical(vertical));
                g.epsg = epsg;
                g.wkt = std::move(wkt);
                g.verticalDatum = std::move(datum);
                return g;
            },
            "origin"_a, "spacing"_a, "rotation"_a = 0.0, "vertical"_a = "up", "epsg"_a = 0, "wkt"_a = "",
            "vertical_datum"_a = "",
            "A georeference from the CRS position of the corner of voxel (0, 0, 0), the voxel spacing (CRS units per "
            "voxel along i, j, k; positive) and a rotation of the i/j axes about the vertical (degrees, "
            "counter-clockwise from CRS X). With vertical='down', CRS Z is a depth: Z = origin[2] - k * spacing[2].")
        .def_prop_rw("voxel_to_crs", &matrixArray,
                     [](qs::Georeference& g, const Matrix& m) { g.voxelToCrs = matrixFrom(m); },
                     nb::for_getter(nb::rv_policy::automatic),
                     "The 4x4 row-major voxel -> CRS affine matrix (a copy; assign a new one to change it).")
        .def_rw("epsg", &qs::Georeference::epsg, "EPSG code of the (horizontal or compound) CRS; 0: none.")
        .def_rw("wkt", &qs::Georeference::wkt, "WKT of the CRS, verbatim; may be empty.")
        .def_prop_rw(
            "vertical", [](const qs::Georeference& g) { return std::string(verticalName(g.vertical)); },
            [](qs::Georeference& g, const std::string& v) { g.vertical = parseVertical(v); },
            "'up' when CRS Z is an elevation (grows with k), 'down' when it is a depth.")
        .def_rw("vertical_datum", &qs::Georeference::verticalDatum, "Vertical datum, e.g. 'NAP'; may be empty.")
        .def_rw("linear_unit", &qs::Georeference::linearUnit, "Linear unit of the CRS, e.g. 'metre'.")
        .def(
            "voxel_to_world",
            [](const qs::Georeference& g, const Points& p) {
                return mapPoints(p, [&g](const qs::Vec3& v) { return qs::voxelToCrs(g, v); });
            },
            "points"_a, "(N, 3) continuous voxel points (x, y, z) to CRS points (X, Y, Z).")
        .def(
            "world_to_voxel",
            [](const qs::Georeference& g, const Points& p) {
                const InverseAffine inv(g);
                return mapPoints(p, inv);
            },
            "points"_a, "(N, 3) CRS points (X, Y, Z) to continuous voxel points (x, y, z).")
        .def(
            "geotransform",
            [](const qs::Georeference& g) {
                const auto gt = unwrap(qs::columnGeotransform(g));
                return std::make_tuple(gt[0], gt[1], gt[2], gt[3], gt[4], gt[5]);
            },
            "GDAL geotransform of the column grid: the corner (i, j) is at X = gt[0] + i*gt[1] + j*gt[2], "
            "Y = gt[3] + i*gt[4] + j*gt[5] (row j = voxel y). UnsupportedError when X/Y depend on k.")
        .def(
            "grid_mapping",
            [](const qs::Georeference& g) {
                nb::dict d;
                if (g.epsg == 0 && g.wkt.empty()) return d;
                const qs::CrsExport e = unwrap(qs::exportCrs(g));
                if (!e.cfGridMappingName.empty()) d["grid_mapping_name"] = e.cfGridMappingName;
                for (const auto& [name, values] : e.cfNumbers) {
                    if (values.size() == 1)
                        d[nb::cast(name)] = values[0];
                    else
                        d[nb::cast(name)] = nb::cast(values);
                }
                for (const auto& [name, text] : e.cfText) d[nb::cast(name)] = text;
                d["crs_wkt"] = e.wkt;
                d["spatial_ref"] = e.wkt;
                if (e.epsg) d["epsg_code"] = e.epsg;
                return d;
            },
            "The CRS as the attributes of a CF grid mapping variable, through PROJ: grid_mapping_name and its "
            "parameters where CF names the projection, crs_wkt and spatial_ref (the georeference's WKT, else PROJ's "
            "WKT1 of its EPSG code), epsg_code. {} when no CRS is declared; UnsupportedError for an EPSG code PROJ "
            "does not know.")
        .def("__eq__", &equals<qs::Georeference>, "other"_a)
        .def("__repr__", &georefRepr)
        .def("__getstate__",
             [](const qs::Georeference& g) {
                 return std::make_tuple(g.voxelToCrs, g.epsg, g.wkt, std::string(verticalName(g.vertical)), g.verticalDatum,
                                        g.linearUnit);
             })
        .def("__setstate__",
             [](qs::Georeference& g, const std::tuple<std::array<double, 16>, uint32_t, std::string, std::string,
                                                      std::string, std::string>& s) {
                 new (&g) qs::Georeference();
                 g.voxelToCrs = std::get<0>(s);
                 g.epsg = std::get<1>(s);
                 g.wkt = std::get<2>(s);
                 g.vertical = parseVertical(std::get<3>(s));
                 g.verticalDatum = std::get<4>(s);
                 g.linearUnit = std::get<5>(s);
             });
}

}  // namespace qspy
