// qs surface FILE --attr A -o OUT.asc|.tif|.exr: a unit's top or bottom as a grid.
// qs mesh FILE --attr A -o OUT.ply|.obj|.off|.stl|.ts|.vtp [--max-error E] [--solid]: as a mesh.
// Both read the unit's extent straight from the tree (qs::unitExtent), never a dense
// decode, and write in the file's CRS when it has a georeference (voxel units otherwise).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "qs/convert/grid.h"
#include "qs/convert/mesh.h"
#include "world.h"

namespace qs::cli {

namespace {

struct UnitArgs {
    std::string file, attr, out, occurrence = "envelope", variable;
    bool json = false;
};

void addUnitOptions(CLI::App* cmd, UnitArgs& a, const char* outHelp) {
    cmd->add_option("FILE", a.file, "A .qs file")->required();
    addVariableOption(cmd, a.variable);
    cmd->add_option("--attr", a.attr, "The unit: an attribute value or a unit name from the attribute table")
        ->required();
    cmd->add_option("-o,--output", a.out, outHelp)->required();
    cmd->add_option("--occurrence", a.occurrence,
                    "Where the unit occurs in several runs of a column: envelope (top of the uppermost run, bottom "
                    "of the lowermost), upper or lower (that run only)")
        ->default_val("envelope");
    cmd->add_flag("--json", a.json, "Print JSON instead of the summary line");
}

Occurrence parseOccurrence(const std::string& s) {
    if (s == "envelope") return Occurrence::kEnvelope;
    if (s == "upper") return Occurrence::kUppermost;
    if (s == "lower") return Occurrence::kLowermost;
    fail("--occurrence must be envelope, upper or lower (got '" + s + "')");
}

struct Unit {
    QuadStack q;
    uint32_t value = 0;
    std::string label;  // "unit 3 (sand)"
    UnitExtent extent;
};

Unit loadUnit(const UnitArgs& a) {
    Unit u{openQuadStack(a.file, true, a.variable), 0, {}, {}};
    u.value = resolveUnit(u.q, a.attr);
    const std::string name = unitName(u.q, u.value);
    u.label = "unit " + std::to_string(u.value) + (name.empty() ? "" : " (" + name + ")");
    u.extent = unwrap(unitExtent(u.q, u.value, parseOccurrence(a.occurrence)));
    if (u.extent.presentColumns() == 0) fail(u.label + " does not occur in '" + a.file + "'");
    return u;
}

std::string frameText(const QuadStack& q) {
    if (!q.georef()) return "voxel units (the file has no georeference)";
    const Georeference& g = *q.georef();
    std::string s = g.epsg ? "EPSG:" + std::to_string(g.epsg) : (g.wkt.empty() ? "no CRS" : "WKT CRS");
    s += g.vertical == VerticalAxis::kUp ? ", z = elevation" : ", z = depth";
    if (!g.verticalDatum.empty()) s += " (" + g.verticalDatum + ")";
    return s + ", " + g.linearUnit;
}

// What both commands report in JSON: the unit, the output and the frame of its coordinates.
nlohmann::json unitJson(const UnitArgs& a, const QuadStack& q, uint32_t value) {
    return {{"file", a.file},
            {"output", a.out},
            {"unit", {{"value", value}, {"name", unitName(q, value)}}},
            {"occurrence", a.occurrence},
            {"crs", crsJson(q)},
            {"frame", frameText(q)}};
}

struct SurfaceArgs : UnitArgs {
    std::string which = "top";
    double nodata = -9999.0;
};

void runSurface(const SurfaceArgs& a) {
    if (a.which != "top" && a.which != "bottom") fail("--which must be top or bottom (got '" + a.which + "')");
    const Unit u = loadUnit(a);
    const SurfaceSide side = a.which == "top" ? SurfaceSide::kTop : SurfaceSide::kBottom;
    const Georeference* g = u.q.georef() ? &*u.q.georef() : nullptr;
    const SurfaceGrid grid = unwrap(surfaceGrid(u.extent, side, g));
    convert::GridWriteOptions o;
    o.nodata = a.nodata;
    o.description = a.which + " of " + u.label;
    check(convert::writeGrid(a.out, grid, g, o));
    double lo = INFINITY, hi = -INFINITY;
    for (double z : grid.z)
        if (!std::isnan(z)) lo = std::min(lo, z), hi = std::max(hi, z);
    if (a.json) {
        nlohmann::json j = unitJson(a, u.q, u.value);
        j["which"] = a.which;
        j["columns"] = {grid.width, grid.height};
        j["present_columns"] = u.extent.presentColumns();
        j["z"] = {lo, hi};
        std::cout << j.dump(2) << "\n";
        return;
    }
    std::printf("wrote %s: %s of %s, %ux%u columns, %llu present, z %.3f .. %.3f [%s]\n", a.out.c_str(), a.which.c_str(),
                u.label.c_str(), grid.width, grid.height, (unsigned long long)u.extent.presentColumns(), lo, hi,
                frameText(u.q).c_str());
}

struct MeshArgs : UnitArgs {
    double maxError = 0.0;
    bool solid = false;
};

void runMesh(const MeshArgs& a) {
    const Unit u = loadUnit(a);
    convert::MeshOptions o;
    o.maxError = a.maxError;
    o.solid = a.solid;
    const std::string name = unitName(u.q, u.value);
    o.name = name.empty() ? "unit " + std::to_string(u.value) : name;
    o.value = u.value;
    const AttributeInfo* info = u.q.attributes().find(u.value);
    o.rgba = info ? info->rgba : defaultAttributeColour(u.value);
    const Georeference* g = u.q.georef() ? &*u.q.georef() : nullptr;
    const convert::MeshStats st = unwrap(convert::writeUnitMesh(a.out, u.extent, g, o));
    if (a.json) {
        nlohmann::json j = unitJson(a, u.q, u.value);
        j["solid"] = a.solid;
        j["prj"] = st.prjPath.empty() ? nlohmann::json(nullptr) : nlohmann::json(st.prjPath);
        j["vertices"] = st.verticesAfter;
        j["triangles"] = st.facesAfter;
        j["full_resolution"] = {{"vertices", st.verticesBefore}, {"triangles", st.facesBefore}};
        j["max_error"] = st.maxError;
        j["error_bound"] = a.maxError;
        j["split_vertices"] = st.splitVertices;
        j["uncovered_columns"] = st.uncoveredColumns;
        j["seconds"] = st.seconds;
        std::cout << j.dump(2) << "\n";
        return;
    }
    std::printf("wrote %s: %s of %s, %llu vertices, %llu triangles (full resolution: %llu vertices, %llu triangles), "
                "max vertical error %.6g (bound %.6g) [%s], %.2f s\n",
                a.out.c_str(), a.solid ? "solid" : "top", u.label.c_str(), (unsigned long long)st.verticesAfter,
                (unsigned long long)st.facesAfter, (unsigned long long)st.verticesBefore,
                (unsigned long long)st.facesBefore, st.maxError, a.maxError, frameText(u.q).c_str(), st.seconds);
    if (!st.prjPath.empty()) std::printf("wrote %s: the CRS (ESRI WKT)\n", st.prjPath.c_str());
    if (st.splitVertices)
        std::printf("note: %llu column centres where the unit's footprint touches itself diagonally were split to keep "
                    "the mesh a 2-manifold\n",
                    (unsigned long long)st.splitVertices);
    if (st.uncoveredColumns)
        std::printf("note: %llu present columns have no full cell of four present columns and are not in the mesh\n",
                    (unsigned long long)st.uncoveredColumns);
}

}  // namespace

void registerSurface(CLI::App& app) {
    auto a = std::make_shared<SurfaceArgs>();
    CLI::App* cmd = app.add_subcommand("surface", "A unit's top or bottom as a georeferenced grid (.asc, .tif, .exr)");
    addUnitOptions(cmd, *a, "Output grid: .asc (ESRI ASCII + .prj), .tif (GeoTIFF) or .exr (float)");
    cmd->add_option("--which", a->which, "top or bottom")->default_val("top");
    cmd->add_option("--nodata", a->nodata, "Value written where the unit is absent (.asc, .tif)")->default_val(-9999);
    cmd->callback([a] { runSurface(*a); });

    auto m = std::make_shared<MeshArgs>();
    CLI::App* mc = app.add_subcommand("mesh", "A unit's top (or its closed solid) as a triangle mesh (.ply, .obj, .off, .stl, GOCAD .ts, VTK .vtp)");
    addUnitOptions(mc, *m, "Output mesh: .ply, .obj, .off, .stl (ASCII), .ts (GOCAD TSurf, named and coloured after the unit) or .vtp (VTK PolyData)");
    mc->add_option("--max-error", m->maxError,
                   "Simplify (CGAL edge collapse) while every column centre stays within E of the true surface, "
                   "vertically, in CRS units (voxels without a georeference); 0 keeps full resolution")
        ->default_val(0);
    mc->add_flag("--solid", m->solid, "Closed solid of the unit: top, bottom and side walls");
    mc->callback([m] { runMesh(*m); });
}

}  // namespace qs::cli
