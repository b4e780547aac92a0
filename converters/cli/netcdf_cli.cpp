#include "netcdf_cli.h"

#include <algorithm>
#include <tuple>
#include <iostream>
#include <nlohmann/json.hpp>

#include "progress.h"
#include "qs/convert/netcdf.h"

namespace qs::cli {

namespace {

VolumeInput openOne(const std::string& path, const std::string& variable, uint64_t maxVoxelsPerByte,
                    std::optional<double> tolerance) {
    convert::NetcdfImportOptions o;
    o.variable = variable;
    o.tolerance = tolerance;
    if (maxVoxelsPerByte) o.maxVoxelsPerByte = maxVoxelsPerByte;
    std::unique_ptr<convert::NetcdfSource> src = unwrap(convert::NetcdfSource::open(path, o));
    for (const std::string& n : src->notes()) std::cerr << "qs: note: " << path << ": " << n << "\n";
    VolumeInput in;
    convert::RawSidecar sc;
    sc.desc = src->desc();
    sc.attributes = src->attributes();
    if (src->georef()) {
        const auto& m = src->georef()->voxelToCrs;
        sc.voxelSize = {std::abs(m[0]), std::abs(m[5]), std::abs(m[10])};
    }
    in.sidecar = sc;
    std::tie(in.scaleFactor, in.addOffset) = src->quantization();
    in.georef = src->georef();
    in.layoutJson = src->layoutJson();
    in.source = std::move(src);
    in.format = "netcdf";
    in.name = variable;
    // The variable's CF units (e.g. "1" for a class code or a probability), kept in VARS.
    const nlohmann::json layout = nlohmann::json::parse(in.layoutJson, nullptr, false);
    if (layout.is_object() && layout.contains("attributes") && layout["attributes"].is_object() &&
        layout["attributes"].contains("units") && layout["attributes"]["units"].is_string())
        in.units = layout["attributes"]["units"].get<std::string>();
    return in;
}

std::string shapeText(const convert::NetcdfVariableShape& s) {
    std::string t = "(";
    for (int d = 0; d < 3; ++d)
        t += (d ? ", " : "") + s.dimensions[size_t(d)] + " " + std::to_string(s.lengths[size_t(d)]);
    return t + ")";
}

}  // namespace

VolumeInput openNetcdf(const std::string& path, const std::vector<std::string>& variables, uint64_t maxVoxelsPerByte,
                       const std::map<std::string, double>& tolerances) {
    const std::vector<convert::NetcdfVariableShape> all = unwrap(convert::listNetcdfVariables(path));
    std::vector<std::string> names = variables;
    if (names.empty())
        for (const auto& s : all) names.push_back(s.name);
    if (names.empty()) fail("'" + path + "' has no 3D variable");
    // One grid: every variable with the first one's dimensions (names and lengths), checked
    // before any value is read. A name that is not a 3D variable is left to the importer,
    // whose message says what it is.
    const convert::NetcdfVariableShape* first = nullptr;
    for (const std::string& n : names) {
        const auto it = std::find_if(all.begin(), all.end(), [&](const auto& s) { return s.name == n; });
        if (it == all.end()) continue;
        if (!first) {
            first = &*it;
            continue;
        }
        if (it->dimensions != first->dimensions || it->lengths != first->lengths)
            fail("'" + path + "': variable '" + n + "' " + shapeText(*it) + " is not on the grid of '" + first->name +
                 "' " + shapeText(*first) + ": a .qs file holds one grid; choose variables with --var");
    }
    for (size_t i = 0; i < names.size(); ++i)
        if (std::find(names.begin(), names.begin() + ptrdiff_t(i), names[i]) != names.begin() + ptrdiff_t(i))
            fail("--var names '" + names[i] + "' twice");
    for (const auto& [name, t] : tolerances)
        if (std::find(names.begin(), names.end(), name) == names.end())
            fail("--attr-tolerance " + name + "=...: '" + name + "' is not a variable being imported");
    auto toleranceOf = [&](const std::string& n) -> std::optional<double> {
        const auto it = tolerances.find(n);
        return it == tolerances.end() ? std::nullopt : std::optional<double>(it->second);
    };
    VolumeInput in = openOne(path, names[0], maxVoxelsPerByte, toleranceOf(names[0]));
    for (size_t i = 1; i < names.size(); ++i)
        in.more.push_back(openOne(path, names[i], maxVoxelsPerByte, toleranceOf(names[i])));
    return in;
}

void writeNetcdfOutput(const VolumeInput& in, const std::string& out, bool progress) {
    const std::optional<Georeference> georef = outputGeoref(in);
    std::vector<convert::NetcdfVariableOut> vars;
    for (const VolumeInput* variable : variablesOf(in)) {
        const VolumeInput& v = *variable;
        convert::NetcdfVariableOut o;
        o.source = v.source.get();
        o.layoutJson = v.layoutJson;
        o.name = v.name.empty() ? "class" : v.name;
        o.units = v.units;
        if (v.sidecar) o.attributes = v.sidecar->attributes;
        if (v.quadstack) {
            o.attributes = v.quadstack->attributes();
            // The layout of the variable's import: source.layouts[name] in a file of several
            // variables, source.layout in a file of one.
            const nlohmann::json meta = nlohmann::json::parse(v.quadstack->metadata(), nullptr, false);
            if (meta.is_object() && meta.contains("source") && meta["source"].is_object() &&
                meta["source"].value("format", "") == "netcdf") {
                const nlohmann::json& src = meta["source"];
                if (src.contains("layouts") && src["layouts"].is_object() && src["layouts"].contains(v.name))
                    o.layoutJson = src["layouts"][v.name].dump();
                else if (src.contains("layout") && (in.more.empty() || &v == &in))
                    o.layoutJson = src["layout"].dump();
            }
        }
        vars.push_back(std::move(o));
    }
    convert::NetcdfWriteOptions o;
    {
        ProgressBar bar("netcdf", "voxels", progress);
        o.progress = bar.callback();
        check(convert::writeNetcdfVariables(out, vars, georef, o));
    }
    const Dims& d = in.source->desc().dims;
    std::cout << "wrote " << out << ": " << d.w << "x" << d.h << "x" << d.d << " "
              << (vars[0].layoutJson.empty() ? "(CF layout)" : "(the layout of the original NetCDF file)");
    if (!in.more.empty()) {
        std::cout << ", " << vars.size() << " variables:";
        for (const auto& v : vars) std::cout << " " << v.name;
    }
    std::cout << "\n";
}

}  // namespace qs::cli
