// qs georef FILE [set options]: show or set the georeference (rewrites atomically).
// qs borehole FILE --world X Y | --lonlat LON LAT | --points CSV: units top-down.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "cli.h"
#include "qs/convert/points.h"
#include "world.h"

namespace qs::cli {

namespace {

std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    return buf;
}

std::string kindName(CrsKind k) {
    switch (k) {
        case CrsKind::kNone: return "none";
        case CrsKind::kGeographic: return "geographic";
        case CrsKind::kUtmUps: return "UTM/UPS";
        case CrsKind::kTransverseMercator: return "transverse Mercator";
        case CrsKind::kLocalEnu: return "local east-north-up";
        case CrsKind::kProj: return "projected (PROJ)";
    }
    return "?";
}

// Decomposes M = translate(origin) · rotate_z(rotation) · scale(spacing, ±dz).
void decompose(const Georeference& g, std::array<double, 3>& origin, std::array<double, 3>& spacing, double& rot) {
    const auto& m = g.voxelToCrs;
    origin = {m[3], m[7], m[11]};
    spacing = {std::hypot(m[0], m[4]), std::hypot(m[1], m[5]), std::abs(m[10])};
    rot = std::atan2(m[4], m[0]) * 180.0 / std::numbers::pi;
}

struct GeorefArgs {
    std::string file;
    std::optional<uint32_t> epsg;
    std::string wktFile;
    std::vector<double> origin, spacing;
    std::optional<double> rotation;
    std::string vertical, datum, unit;
    bool json = false;
};

// The georeference as JSON: the CRS and extent (as `qs info --json` gives them), the
// matrix and its decomposition, and the WGS84 position of the corner of voxel (0, 0, 0).
void showGeorefJson(const std::string& file) {
    QuadStack q = openQuadStack(file);
    nlohmann::json j = {{"file", file}, {"georeferenced", q.georef().has_value()}};
    if (q.georef()) {
        const Georeference& g = *q.georef();
        std::array<double, 3> origin, spacing;
        double rot;
        decompose(g, origin, spacing, rot);
        j["crs"] = crsJson(q);
        if (auto crs = describeCrs(g); crs && crs->kind != CrsKind::kNone && j["crs"].is_object()) {
            j["crs"]["kind"] = kindName(crs->kind);
            j["crs"]["backend"] = crs->backend;
        }
        j["voxel_to_crs"] = g.voxelToCrs;
        j["origin"] = origin;
        j["spacing"] = spacing;
        j["rotation"] = rot;
        j["extent"] = extentJson(q);
        j["corner_lonlat"] = nullptr;
        if (auto t = GeoTransform::create(g))
            if (auto c = t->toGeographic(voxelToCrs(g, {0, 0, 0}))) j["corner_lonlat"] = {c->lon, c->lat};
    }
    std::cout << j.dump(2) << "\n";
}

void showGeoref(const std::string& file) {
    QuadStack q = openQuadStack(file);
    if (!q.georef()) {
        std::cout << file << ": no georeference\n";
        return;
    }
    const Georeference& g = *q.georef();
    std::array<double, 3> origin, spacing;
    double rot;
    decompose(g, origin, spacing, rot);
    auto crs = describeCrs(g);
    std::cout << file << ":\n";
    std::cout << "  CRS: " << (g.epsg ? "EPSG:" + std::to_string(g.epsg) : std::string("(no EPSG code)"));
    if (crs) std::cout << ", " << crs->name << " [" << kindName(crs->kind) << (crs->backend.empty() ? "" : ", " + crs->backend) << "]";
    else std::cout << " (" << crs.status().message() << ")";
    std::cout << "\n";
    if (!g.wkt.empty()) std::cout << "  WKT: " << (g.wkt.size() > 120 ? g.wkt.substr(0, 117) + "..." : g.wkt) << "\n";
    std::cout << "  origin (corner of voxel 0,0,0): " << num(origin[0]) << " " << num(origin[1]) << " " << num(origin[2])
              << " " << g.linearUnit << "\n"
              << "  spacing: " << num(spacing[0]) << " " << num(spacing[1]) << " " << num(spacing[2]) << " "
              << g.linearUnit << " per voxel, rotation " << num(rot) << " degrees\n"
              << "  vertical: " << (g.vertical == VerticalAxis::kUp ? "elevation (up)" : "depth (down)")
              << (g.verticalDatum.empty() ? "" : ", datum " + g.verticalDatum) << "\n";
    const Dims& d = q.dims();
    const Vec3 lo = voxelToCrs(g, {0, 0, 0}), hi = voxelToCrs(g, {double(d.w), double(d.h), double(d.d)});
    std::cout << "  extent: x " << num(std::min(lo[0], hi[0])) << " .. " << num(std::max(lo[0], hi[0])) << ", y "
              << num(std::min(lo[1], hi[1])) << " .. " << num(std::max(lo[1], hi[1])) << ", z "
              << num(std::min(lo[2], hi[2])) << " .. " << num(std::max(lo[2], hi[2])) << "\n";
    if (crs && crs->kind != CrsKind::kNone) {
        auto t = GeoTransform::create(g);
        if (t) {
            auto c = t->toGeographic(lo);
            if (c) std::printf("  corner (0, 0) at lon %.7f lat %.7f\n", c->lon, c->lat);
        } else {
            std::cout << "  lon/lat: " << t.status().message() << "\n";
        }
    }
}

void setGeoref(const GeorefArgs& a) {
    // Every variable of the file is kept: they share the georeference.
    Dataset ds = openVariables(a.file, {}).dataset;
    Georeference g = ds.georef.value_or(Georeference{});
    if (a.epsg) {
        g.epsg = *a.epsg;
        if (a.wktFile.empty()) g.wkt.clear();
    }
    if (!a.wktFile.empty()) {
        std::ifstream f(a.wktFile);
        if (!f) fail("cannot read WKT file '" + a.wktFile + "'");
        std::stringstream ss;
        ss << f.rdbuf();
        g.wkt = ss.str();
        while (!g.wkt.empty() && std::isspace(static_cast<unsigned char>(g.wkt.back()))) g.wkt.pop_back();
        check(checkWkt(g.wkt));
    }
    if (!a.vertical.empty()) {
        if (a.vertical != "up" && a.vertical != "down") fail("--vertical must be up or down");
        g.vertical = a.vertical == "up" ? VerticalAxis::kUp : VerticalAxis::kDown;
    }
    std::array<double, 3> origin, spacing;
    double rot;
    decompose(g, origin, spacing, rot);
    if (!a.origin.empty()) origin = {a.origin[0], a.origin[1], a.origin[2]};
    if (!a.spacing.empty()) spacing = {a.spacing[0], a.spacing[1], a.spacing[2]};
    if (a.rotation) rot = *a.rotation;
    for (double s : spacing)
        if (!(s > 0) || !std::isfinite(s)) fail("--spacing values must be positive finite numbers");
    for (double o : origin)
        if (!std::isfinite(o)) fail("--origin values must be finite numbers");
    if (!std::isfinite(rot)) fail("--rotation must be a finite number of degrees");
    const Georeference shape = Georeference::fromOriginSpacing(origin, spacing, rot, g.vertical);
    g.voxelToCrs = shape.voxelToCrs;
    if (!a.datum.empty()) g.verticalDatum = a.datum;
    if (!a.unit.empty()) g.linearUnit = a.unit;
    auto crs = describeCrs(g);
    if (!crs) fail(crs.status());
    // The check the reader makes (spec §11.1), before the file is replaced.
    check(checkGeoref(g).withContext("georeference of '" + a.file + "': "));
    ds.georef = g;
    // The file keeps its storage: a compact file is rewritten compact.
    FileInfo fi;
    unwrap(readFile(a.file, {}, &fi));
    WriteOptions wo;
    if (fi.features & (kFeatureCompressed | kFeatureCodec6)) wo.storage = WriteOptions::Storage::kCompact;
    check(writeFile(ds, a.file, wo));
    std::cout << "updated the georeference of " << a.file << "\n";
}

struct BoreholeArgs {
    std::string file;
    std::vector<std::string> variables;
    std::vector<double> world, lonlat;
    std::string points;
    bool csv = false, json = false;
};

struct Location {
    std::string id;
    double x, y;  // CRS
};

// Points from a CSV table (GDAL's CSV driver: quoted cells, ',', ';' or tab): columns
// x,y (also easting/northing) in the CRS or lon,lat (longitude/latitude) in degrees,
// header names in any case, and an optional id (or name).
std::vector<Location> readPoints(const std::string& path, const QuadStack& q) {
#ifndef QS_HAVE_GIS
    (void)q;
    fail("points file '" + path + "': CSV tables are read through GDAL, and this qs was " QS_GIS_ABSENT);
#else
    const convert::CsvTable t = unwrap(convert::readCsvTable(path));
    const int ix = convert::csvColumn(t, {"x", "easting"}), iy = convert::csvColumn(t, {"y", "northing"});
    const int ilon = convert::csvColumn(t, {"lon", "longitude"}), ilat = convert::csvColumn(t, {"lat", "latitude"});
    const int iid = convert::csvColumn(t, {"id", "name"});
    const bool geo = (ix < 0 || iy < 0) && ilon >= 0 && ilat >= 0;
    if (!geo && (ix < 0 || iy < 0)) {
        std::string cols;
        for (const auto& c : t.columns) cols += (cols.empty() ? "" : ", ") + c;
        fail("points file '" + path + "' needs a header with columns x,y (CRS) or lon,lat (degrees); it has: " +
             (cols.empty() ? std::string("none") : cols));
    }
    std::optional<GeoTransform> tr;
    if (geo) tr = requireGeoTransform(q);
    std::vector<Location> pts;
    for (size_t r = 0; r < t.rows.size(); ++r) {
        const auto& cells = t.rows[r];
        if (std::all_of(cells.begin(), cells.end(), [](const std::string& c) {
                return std::all_of(c.begin(), c.end(), [](unsigned char ch) { return std::isspace(ch); });
            }))
            continue;  // a blank line
        Location p;
        p.id = iid >= 0 && !cells[size_t(iid)].empty() ? cells[size_t(iid)] : std::to_string(pts.size() + 1);
        if (geo) {
            const double lon = unwrap(convert::csvNumber(t, path, r, ilon)), lat = unwrap(convert::csvNumber(t, path, r, ilat));
            const Vec3 c = unwrap(tr->fromGeographic({lon, lat, 0}));
            p.x = c[0], p.y = c[1];
        } else {
            p.x = unwrap(convert::csvNumber(t, path, r, ix)), p.y = unwrap(convert::csvNumber(t, path, r, iy));
        }
        pts.push_back(p);
    }
    return pts;
#endif
}

void runBorehole(const BoreholeArgs& a) {
    const OpenedVariables opened = openVariables(a.file, a.variables);
    const bool several = opened.picked.size() > 1;
    const QuadStack& q = opened.dataset.variables[opened.picked[0]].data;
    const Georeference& g = requireGeoref(q);
    const bool depth = g.vertical == VerticalAxis::kDown;
    const char* topName = depth ? "top_depth" : "top_elevation";
    const char* bottomName = depth ? "bottom_depth" : "bottom_elevation";
    std::vector<Location> pts;
    const bool batch = !a.points.empty();
    if (batch) {
        pts = readPoints(a.points, q);
    } else if (a.world.size() == 2) {
        pts.push_back({"1", a.world[0], a.world[1]});
    } else if (a.lonlat.size() == 2) {
        const Vec3 c = unwrap(requireGeoTransform(q).fromGeographic({a.lonlat[0], a.lonlat[1], 0}));
        pts.push_back({"1", c[0], c[1]});
    } else {
        fail("give --world X Y, --lonlat LON LAT or --points FILE.csv");
    }
    // The unit's name; runs of the nodata value (above the land surface, say) read "nodata".
    auto label = [](const QuadStack& v, uint32_t value) {
        const std::string n = unitName(v, value);
        return n.empty() && v.nodata() && *v.nodata() == value ? std::string("nodata") : n;
    };
    nlohmann::json all = nlohmann::json::array();
    // Several variables: one more CSV column, one table (text) or intervals array (JSON) each.
    if (a.csv)
        std::cout << "id,x,y," << (several ? "variable," : "") << "value,name," << topName << "," << bottomName
                  << ",thickness\n";
    for (const Location& p : pts) {
        std::array<uint32_t, 2> column{};
        nlohmann::json perVariable = nlohmann::json::array();
        nlohmann::json ivs;
        bool outside = false;
        for (size_t vi = 0; vi < opened.picked.size() && !outside; ++vi) {
            const Variable& var = opened.dataset.variables[opened.picked[vi]];
            const QuadStack& v = var.data;
            auto bh = boreholeAt(v, p.x, p.y, &column);
            if (!bh) {
                if (!batch) fail(bh.status());
                std::cerr << "qs: warning: point " << p.id << ": " << bh.status().message() << "\n";
                if (a.csv) std::cout << p.id << "," << num(p.x) << "," << num(p.y) << (several ? ",," : ",") << ",,,,\n";
                if (a.json)
                    all.push_back({{"id", p.id}, {"x", p.x}, {"y", p.y}, {"intervals", nullptr}, {"error", bh.status().message()}});
                if (!a.csv && !a.json) std::cout << "point " << p.id << ": outside the model\n";
                outside = true;
                continue;
            }
            const std::string varColumn = several ? var.name + "," : std::string();
            if (a.csv) {
                for (const auto& iv : *bh)
                    std::cout << p.id << "," << num(p.x) << "," << num(p.y) << "," << varColumn << iv.value << ","
                              << label(v, iv.value) << "," << num(iv.top) << "," << num(iv.bottom) << ","
                              << num(iv.thickness) << "\n";
            } else if (a.json) {
                ivs = nlohmann::json::array();
                for (const auto& iv : *bh)
                    ivs.push_back({{"value", iv.value}, {"name", label(v, iv.value)}, {"nodata", v.nodata() && *v.nodata() == iv.value},
                                   {topName, iv.top}, {bottomName, iv.bottom}, {"thickness", iv.thickness}});
                perVariable.push_back({{"variable", var.name}, {"intervals", ivs}});
            } else {
                if (vi == 0)
                    std::cout << "borehole " << p.id << " at (" << num(p.x) << ", " << num(p.y) << ") " << g.linearUnit
                              << ", voxel column (" << column[0] << ", " << column[1] << ")"
                              << (g.verticalDatum.empty() ? "" : ", " + std::string(depth ? "depth" : "elevation") + " in " + g.verticalDatum)
                              << "\n";
                if (several) std::cout << "  variable " << var.name << ":\n";
                std::printf("  %12s %12s %10s %6s  %s\n", depth ? "top depth" : "top", depth ? "bottom depth" : "bottom",
                            "thickness", "value", "unit");
                for (const auto& iv : *bh)
                    std::printf("  %12.3f %12.3f %10.3f %6u  %s\n", iv.top, iv.bottom, iv.thickness, iv.value,
                                label(v, iv.value).c_str());
            }
        }
        if (a.json && !outside) {
            if (several)
                all.push_back({{"id", p.id}, {"x", p.x}, {"y", p.y}, {"column", column}, {"variables", perVariable}});
            else
                all.push_back({{"id", p.id}, {"x", p.x}, {"y", p.y}, {"column", column}, {"intervals", ivs}});
        }
    }
    if (a.json) {
        const nlohmann::json meta = {{"crs", g.epsg ? "EPSG:" + std::to_string(g.epsg) : std::string()},
                                     {"vertical", depth ? "depth" : "elevation"},
                                     {"vertical_datum", g.verticalDatum},
                                     {"unit", g.linearUnit}};
        if (batch) {
            std::cout << nlohmann::json{{"meta", meta}, {"boreholes", all}}.dump(2) << "\n";
        } else {
            nlohmann::json one = all.at(0);
            one["meta"] = meta;
            std::cout << one.dump(2) << "\n";
        }
    }
}

}  // namespace

void registerGeoref(CLI::App& app) {
    auto a = std::make_shared<GeorefArgs>();
    CLI::App* cmd = addFileCommand(app, "georef", "Show the georeference of a .qs file, or set it (rewrites atomically)",
                                   a->file, "A .qs file");
    cmd->add_option("--epsg", a->epsg, "EPSG code of the CRS (e.g. 28992, 32631)");
    cmd->add_option("--wkt", a->wktFile, "File holding the CRS as WKT (stored verbatim)");
    cmd->add_option("--origin", a->origin, "CRS coordinates of the corner of voxel (0,0,0): X Y Z")->expected(3);
    cmd->add_option("--spacing", a->spacing, "Voxel size along x, y, z in CRS units: DX DY DZ")->expected(3);
    cmd->add_option("--rotation", a->rotation, "Rotation of the grid about the vertical (degrees, counter-clockwise)");
    cmd->add_option("--vertical", a->vertical, "Vertical axis of the CRS: up (elevation) or down (depth)");
    cmd->add_option("--datum", a->datum, "Vertical datum name (e.g. NAP)");
    cmd->add_option("--unit", a->unit, "Linear unit name (default metre)");
    cmd->add_flag("--json", a->json, "Print JSON (after setting: the new georeference)");
    cmd->callback([a] {
        const bool set = a->epsg || !a->wktFile.empty() || !a->origin.empty() || !a->spacing.empty() || a->rotation ||
                         !a->vertical.empty() || !a->datum.empty() || !a->unit.empty();
        if (set) {
            if (!a->json) return setGeoref(*a);
            captureStdout([&] { setGeoref(*a); });
        }
        if (a->json)
            showGeorefJson(a->file);
        else
            showGeoref(a->file);
    });

    auto b = std::make_shared<BoreholeArgs>();
    CLI::App* bh = addFileCommand(app, "borehole", "Units of the column under a world point, top-down",
                                  b->file, "A georeferenced .qs file");
    bh->add_option("--world", b->world, "X Y in the file's CRS")->expected(2);
    bh->add_option("--lonlat", b->lonlat, "LON LAT (degrees, WGS84)")->expected(2);
    bh->add_option("--points", b->points,
                   "CSV with a header: x,y (CRS; also easting,northing) or lon,lat, optional id; names in any case, "
                   "quoted cells, ',' ';' or tab between cells");
    bh->add_flag("--csv", b->csv, "Print CSV");
    addVariablesOption(bh, b->variables);
    bh->add_flag("--json", b->json,
                 "Print JSON (an object with an 'intervals' array; of several variables, a 'variables' array of "
                 "{variable, intervals})");
    bh->callback([b] { runBorehole(*b); });
}

}  // namespace qs::cli
