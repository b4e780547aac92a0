// qs sample FILE X Y Z and qs column FILE X Y (voxel coordinates, or a world point through
// --world / --lonlat).
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "world.h"

namespace qs::cli {

namespace {

struct SampleArgs {
    std::string file;
    std::vector<std::string> variables;
    std::vector<uint32_t> xyz;
    std::vector<double> world, lonlat;
    bool json = false;
};

struct ColumnArgs {
    std::string file;
    std::vector<std::string> variables;
    std::optional<uint32_t> x, y;
    std::vector<double> world, lonlat;
    bool json = false;
};

std::string valueName(const QuadStack& q, uint32_t v) {
    const AttributeInfo* a = q.attributes().find(v);
    return a && !a->name.empty() ? a->name : "";
}

// The variables a query reports: every one of the file, or those of --var. A file of one
// variable (or one picked) prints as a single-variable file always has.
struct Picked {
    OpenedVariables opened;
    const QuadStack& first() const { return opened.dataset.variables[opened.picked[0]].data; }
    bool several() const { return opened.picked.size() > 1; }
};

nlohmann::json valueJson(const QuadStack& q, uint32_t v) {
    return {{"value", v}, {"name", valueName(q, v)}, {"nodata", q.nodata() && *q.nodata() == v}};
}

// One point of `qs sample`, every picked variable: text "NAME: VALUE [LABEL]; ..." or JSON.
nlohmann::json samplePoint(const Picked& p, uint32_t x, uint32_t y, uint32_t z, bool json) {
    nlohmann::json vars = nlohmann::json::array();
    std::string line;
    for (size_t i : p.opened.picked) {
        const Variable& v = p.opened.dataset.variables[i];
        const uint32_t value = unwrap(v.data.sample(x, y, z));
        nlohmann::json j = valueJson(v.data, value);
        j["variable"] = v.name;
        vars.push_back(j);
        const std::string n = valueName(v.data, value);
        line += (line.empty() ? "" : "; ") + v.name + ": " + std::to_string(value) + (n.empty() ? "" : " " + n);
    }
    if (!json) std::cout << line;
    return {{"voxel", {x, y, z}}, {"variables", vars}};
}

}  // namespace

void registerQuery(CLI::App& app) {
    auto s = std::make_shared<SampleArgs>();
    CLI::App* cmd = addFileCommand(app, "sample", "Print the value of voxel (X, Y, Z)", s->file, "A .qs file");
    cmd->add_option("XYZ", s->xyz, "Voxel coordinates X Y Z (several triples allowed)");
    cmd->add_option("--world", s->world, "A point X Y Z in the file's CRS (its units and vertical)")->expected(3);
    cmd->add_option("--lonlat", s->lonlat, "A point LON LAT (degrees, WGS84) and ELEV (the CRS's vertical)")
        ->expected(3);
    addVariablesOption(cmd, s->variables);
    cmd->add_flag("--json", s->json,
                  "Print JSON: an array of {voxel, value, name, nodata} (and world for --world/--lonlat); of "
                  "several variables, {voxel, variables: [{variable, value, name, nodata}, ...]}");
    cmd->callback([s] {
        const Picked picked{openVariables(s->file, s->variables)};
        const QuadStack& q = picked.first();
        auto sampleJson = [&](const std::array<uint32_t, 3>& ijk, uint32_t v) {
            nlohmann::json j = valueJson(q, v);
            j["voxel"] = ijk;
            return j;
        };
        if (!s->world.empty() || !s->lonlat.empty()) {
            const Georeference& g = requireGeoref(q);
            Vec3 p{};
            if (!s->world.empty()) {
                p = {s->world[0], s->world[1], s->world[2]};
            } else {
                p = unwrap(requireGeoTransform(q).fromGeographic({s->lonlat[0], s->lonlat[1], s->lonlat[2]}));
            }
            const auto ijk = unwrap(crsToVoxelIndex(g, q.dims(), p));
            if (picked.several()) {
                nlohmann::json j = samplePoint(picked, ijk[0], ijk[1], ijk[2], s->json);
                j["world"] = p;
                if (!s->lonlat.empty()) j["lonlat"] = s->lonlat;
                if (s->json)
                    std::cout << nlohmann::json::array({j}).dump(2) << "\n";
                else
                    std::cout << " (voxel " << ijk[0] << " " << ijk[1] << " " << ijk[2] << ")\n";
                return;
            }
            const uint32_t v = q.sampleUnchecked(ijk[0], ijk[1], ijk[2]);
            if (s->json) {
                nlohmann::json j = sampleJson(ijk, v);
                j["world"] = p;
                if (!s->lonlat.empty()) j["lonlat"] = s->lonlat;
                std::cout << nlohmann::json::array({j}).dump(2) << "\n";
                return;
            }
            std::cout << v;
            const std::string n = valueName(q, v);
            if (!n.empty()) std::cout << " " << n;
            std::cout << " (voxel " << ijk[0] << " " << ijk[1] << " " << ijk[2] << ")\n";
            return;
        }
        if (s->xyz.empty() || s->xyz.size() % 3) fail("sample needs voxel coordinates in triples X Y Z, or --world / --lonlat");
        nlohmann::json all = nlohmann::json::array();
        for (size_t i = 0; i < s->xyz.size(); i += 3) {
            if (picked.several()) {
                all.push_back(samplePoint(picked, s->xyz[i], s->xyz[i + 1], s->xyz[i + 2], s->json));
                if (!s->json) std::cout << "\n";
                continue;
            }
            const uint32_t v = unwrap(q.sample(s->xyz[i], s->xyz[i + 1], s->xyz[i + 2]));
            if (s->json) {
                all.push_back(sampleJson({s->xyz[i], s->xyz[i + 1], s->xyz[i + 2]}, v));
                continue;
            }
            std::cout << v;
            const std::string n = valueName(q, v);
            if (!n.empty()) std::cout << " " << n;
            std::cout << "\n";
        }
        if (s->json) std::cout << all.dump(2) << "\n";
    });

    auto c = std::make_shared<ColumnArgs>();
    CLI::App* col = addFileCommand(app, "column", "Print the runs of column (X, Y), bottom-up", c->file, "A .qs file");
    col->add_option("X", c->x, "Column x (voxels)");
    col->add_option("Y", c->y, "Column y (voxels)");
    col->add_option("--world", c->world, "The column under a point X Y in the file's CRS (its units)")->expected(2);
    col->add_option("--lonlat", c->lonlat, "The column under a point LON LAT (degrees, WGS84)")->expected(2);
    addVariablesOption(col, c->variables);
    col->add_flag("--json", c->json,
                  "Print JSON: {x, y, runs: [{value, bottom, top, name}]} (and world / lonlat for --world / "
                  "--lonlat); of several variables, {x, y, variables: [{variable, runs}, ...]}");
    col->callback([c] {
        const Picked picked{openVariables(c->file, c->variables)};
        const bool located = !c->world.empty() || !c->lonlat.empty();
        if (located && (c->x || c->y)) fail("column takes voxel coordinates X Y or --world / --lonlat, not both");
        if (!c->world.empty() && !c->lonlat.empty()) fail("give --world or --lonlat, not both");
        if (!located && !(c->x && c->y)) fail("column needs voxel coordinates X Y, or --world X Y / --lonlat LON LAT");
        nlohmann::json where = nlohmann::json::object();
        if (located) {
            const QuadStack& q = picked.first();
            Vec3 p{};
            if (!c->world.empty()) {
                p = {c->world[0], c->world[1], 0.0};
            } else {
                p = unwrap(requireGeoTransform(q).fromGeographic({c->lonlat[0], c->lonlat[1], 0.0}));
                where["lonlat"] = c->lonlat;
            }
            where["world"] = {p[0], p[1]};
            const auto ij = worldColumn(q, p[0], p[1]);
            c->x = ij[0];
            c->y = ij[1];
            if (!c->json) {
                char buf[128];
                std::snprintf(buf, sizeof buf, "column (%u, %u) under (%.10g, %.10g)\n", ij[0], ij[1], p[0], p[1]);
                std::cout << buf;
            }
        }
        const uint32_t cx = *c->x, cy = *c->y;
        auto header = [&](nlohmann::json j) {
            j.update(where);
            return j;
        };
        std::vector<ColumnRun> runs;
        if (picked.several()) {
            nlohmann::json vars = nlohmann::json::array();
            for (size_t i : picked.opened.picked) {
                const Variable& v = picked.opened.dataset.variables[i];
                check(v.data.column(cx, cy, runs));
                nlohmann::json j = nlohmann::json::array();
                if (!c->json) std::cout << "variable " << v.name << ":\n" << "value  bottom     top  thickness  name\n";
                for (const auto& r : runs) {
                    j.push_back({{"value", r.value}, {"bottom", r.bottom}, {"top", r.top}, {"name", valueName(v.data, r.value)}});
                    char buf[96];
                    std::snprintf(buf, sizeof buf, "%5u %7u %7u %10u  ", r.value, r.bottom, r.top, r.top - r.bottom);
                    if (!c->json) std::cout << buf << valueName(v.data, r.value) << "\n";
                }
                vars.push_back({{"variable", v.name}, {"runs", j}});
            }
            if (c->json) std::cout << header({{"x", cx}, {"y", cy}, {"variables", vars}}).dump(2) << "\n";
            return;
        }
        const QuadStack& q = picked.first();
        check(q.column(cx, cy, runs));
        if (c->json) {
            nlohmann::json j = nlohmann::json::array();
            for (const auto& r : runs)
                j.push_back({{"value", r.value}, {"bottom", r.bottom}, {"top", r.top}, {"name", valueName(q, r.value)}});
            std::cout << header({{"x", cx}, {"y", cy}, {"runs", j}}).dump(2) << "\n";
            return;
        }
        std::cout << "value  bottom     top  thickness  name\n";
        for (const auto& r : runs) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "%5u %7u %7u %10u  ", r.value, r.bottom, r.top, r.top - r.bottom);
            std::cout << buf << valueName(q, r.value) << "\n";
        }
    });
}

}  // namespace qs::cli
