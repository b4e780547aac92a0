// qs sample FILE X Y Z and qs column FILE X Y (voxel coordinates).
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "world.h"

namespace qs::cli {

namespace {

struct SampleArgs {
    std::string file;
    std::vector<uint32_t> xyz;
    std::vector<double> world, lonlat;
    bool json = false;
};

struct ColumnArgs {
    std::string file;
    uint32_t x = 0, y = 0;
    bool json = false;
};

std::string valueName(const QuadStack& q, uint32_t v) {
    const AttributeInfo* a = q.attributes().find(v);
    return a && !a->name.empty() ? a->name : "";
}

}  // namespace

void registerQuery(CLI::App& app) {
    auto s = std::make_shared<SampleArgs>();
    CLI::App* cmd = addFileCommand(app, "sample", "Print the value of voxel (X, Y, Z)", s->file, "A .qs file");
    cmd->add_option("XYZ", s->xyz, "Voxel coordinates X Y Z (several triples allowed)");
    cmd->add_option("--world", s->world, "A point X Y Z in the file's CRS (its units and vertical)")->expected(3);
    cmd->add_option("--lonlat", s->lonlat, "A point LON LAT (degrees, WGS84) and ELEV (the CRS's vertical)")
        ->expected(3);
    cmd->add_flag("--json", s->json, "Print JSON: an array of {voxel, value, name, nodata} (and world for --world/--lonlat)");
    cmd->callback([s] {
        QuadStack q = openQuadStack(s->file);
        auto sampleJson = [&](const std::array<uint32_t, 3>& ijk, uint32_t v) {
            return nlohmann::json{{"voxel", ijk}, {"value", v}, {"name", valueName(q, v)},
                                  {"nodata", q.nodata() && *q.nodata() == v}};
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
    col->add_option("X", c->x, "Column x (voxels)")->required();
    col->add_option("Y", c->y, "Column y (voxels)")->required();
    col->add_flag("--json", c->json, "Print JSON");
    col->callback([c] {
        QuadStack q = openQuadStack(c->file);
        std::vector<ColumnRun> runs;
        check(q.column(c->x, c->y, runs));
        if (c->json) {
            nlohmann::json j = nlohmann::json::array();
            for (const auto& r : runs)
                j.push_back({{"value", r.value}, {"bottom", r.bottom}, {"top", r.top}, {"name", valueName(q, r.value)}});
            std::cout << nlohmann::json{{"x", c->x}, {"y", c->y}, {"runs", j}}.dump(2) << "\n";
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
