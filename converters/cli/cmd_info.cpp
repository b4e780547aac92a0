// qs info FILE: header, sections and their share of the file, structure, bpv.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "report.h"
#include "world.h"

namespace qs::cli {

namespace {

struct InfoArgs {
    std::string file;
    bool json = false;
};

void run(const InfoArgs& a) {
    if (extensionOf(a.file) != ".qs") {
        // A volume: print what it is and its SBR size.
        VolumeInput in = openVolume(a.file, {});
        const auto& d = in.source->desc();
        if (a.json) {
            std::cout << nlohmann::json{{"file", a.file},
                                        {"format", in.format},
                                        {"dims", {d.dims.w, d.dims.h, d.dims.d}},
                                        {"type", std::string(attrTypeName(d.type))},
                                        {"nodata", d.nodata ? nlohmann::json(*d.nodata) : nlohmann::json(nullptr)},
                                        {"bytes_dense", d.dims.voxels() * attrBytes(d.type)}}
                             .dump(2)
                      << "\n";
            return;
        }
        std::cout << a.file << ": " << in.format << " volume " << d.dims.w << "x" << d.dims.h << "x" << d.dims.d << " "
                  << attrTypeName(d.type) << ", " << humanBytes(d.dims.voxels() * attrBytes(d.type)) << "\n";
        return;
    }
    FileInfo fi;
    ReadOptions ro;
    QuadStack q = unwrap(readFile(a.file, ro, &fi));
    const SizeBreakdown breakdown = unwrap(sizeBreakdown(q));
    BuildStats st = summarize(q);
    std::copy(std::begin(breakdown.codecCount), std::end(breakdown.codecCount), st.codecCount);
    std::copy(std::begin(breakdown.blockSizeCount), std::end(breakdown.blockSizeCount), st.blockSizeCount);
    st.mipmapBytes = breakdown.mipmaps;
    const Dims& d = q.dims();
    const uint64_t voxels = d.voxels();
    if (a.json) {
        nlohmann::json j;
        j["file"] = a.file;
        j["format_version"] = std::to_string(fi.major) + "." + std::to_string(fi.minor);
        j["file_bytes"] = fi.fileSize;
        j["dims"] = {d.w, d.h, d.d};
        j["type"] = std::string(attrTypeName(q.type()));
        j["nodata"] = q.nodata() ? nlohmann::json(*q.nodata()) : nlohmann::json(nullptr);
        j["voxels"] = voxels;
        j["bpv_file"] = double(fi.fileSize) * 8.0 / double(voxels);
        j["bpv_memory"] = st.bitsPerVoxel();
        nlohmann::json secs = nlohmann::json::array();
        for (const auto& s : fi.sections)
            secs.push_back({{"id", sectionName(s.id)},
                            {"tree_index", s.tree},
                            {"required", bool(s.flags & kSectionFlagRequired)},
                            {"offset", s.offset},
                            {"size", s.size},
                            {"share", double(s.size) / double(fi.fileSize)},
                            {"checksum", s.checksum}});
        j["sections"] = secs;
        nlohmann::json vars = nlohmann::json::array();
        for (const VariableInfo& v : fi.variables)
            vars.push_back({{"name", v.name},
                            {"type", std::string(attrTypeName(v.type))},
                            {"nodata", v.nodata ? nlohmann::json(*v.nodata) : nlohmann::json(nullptr)},
                            {"units", v.units},
                            {"scale_factor", v.scaleFactor},
                            {"add_offset", v.addOffset},
                            {"tree_index", v.tree},
                            {"bytes", variableBytes(fi, v.tree)}});
        // Always present: one entry per variable (a file without VARS holds one unnamed one,
        // whose bytes are its tree's).
        if (vars.empty())
            vars.push_back({{"name", nullptr},
                            {"type", std::string(attrTypeName(q.type()))},
                            {"nodata", q.nodata() ? nlohmann::json(*q.nodata()) : nlohmann::json(nullptr)},
                            {"units", ""},
                            {"scale_factor", 1.0},
                            {"add_offset", 0.0},
                            {"tree_index", 0},
                            {"bytes", variableBytes(fi, 0)}});
        j["variables"] = vars;
        j["structure"] = buildStatsJson(st);
        j["breakdown"] = sizeBreakdownJson(breakdown);
        j["attributes"] = q.attributes().size();
        j["units"] = unitsJson(q);
        j["georeferenced"] = q.georef().has_value();
        j["crs"] = crsJson(q);
        j["extent"] = extentJson(q);
        if (!q.metadata().empty()) {
            auto m = nlohmann::json::parse(q.metadata(), nullptr, false);
            j["metadata"] = m.is_discarded() ? nlohmann::json(q.metadata()) : m;
        }
        std::cout << j.dump(2) << "\n";
        return;
    }
    std::cout << a.file << ": QuadStack format " << fi.major << "." << fi.minor << ", " << humanBytes(fi.fileSize)
              << "\n"
              << "volume: " << d.w << "x" << d.h << "x" << d.d << " " << attrTypeName(q.type()) << ", " << voxels
              << " voxels, nodata " << (q.nodata() ? std::to_string(*q.nodata()) : std::string("none")) << "\n";
    char buf[160];
    // Dense: every variable of a file of several (the structure below is variable 0's).
    uint64_t denseBytesPerVoxel = fi.variables.empty() ? attrBytes(q.type()) : 0;
    for (const VariableInfo& v : fi.variables) denseBytesPerVoxel += attrBytes(v.type);
    std::snprintf(buf, sizeof buf, "size: %s bpv on disk, %s bpv in memory (dense %u bpv: %.1fx smaller)\n",
                  formatBpv(fi.fileSize, voxels).c_str(), formatBpv(st.totalBytes, voxels).c_str(),
                  unsigned(denseBytesPerVoxel * 8), double(voxels * denseBytesPerVoxel) / double(fi.fileSize));
    std::cout << buf;
    if (!fi.variables.empty()) {
        // A file of several variables: each with its type, units and bytes; the rest of
        // this report (structure, attributes) is variable 0's.
        std::cout << "variables: " << fi.variables.size() << " (structure below: " << fi.variables[0].name << ")\n";
        for (const VariableInfo& v : fi.variables) {
            const uint64_t bytes = variableBytes(fi, v.tree);
            std::snprintf(buf, sizeof buf, "  %-16s %-4s units %-8s nodata %-10s %12llu bytes  %5.1f%%",
                          v.name.c_str(), attrTypeName(v.type).data(), v.units.empty() ? "-" : v.units.c_str(),
                          v.nodata ? std::to_string(*v.nodata).c_str() : "none", (unsigned long long)bytes,
                          100.0 * double(bytes) / double(fi.fileSize));
            std::cout << buf;
            if (v.scaleFactor != 1.0 || v.addOffset != 0.0)
                std::cout << "  value = code x " << v.scaleFactor << " + " << v.addOffset;
            std::cout << "\n";
        }
    }
    std::cout << "sections:\n";
    for (const auto& s : fi.sections) {
        std::snprintf(buf, sizeof buf, "  %-4s %-8s offset %10llu  size %12llu  %5.1f%%", sectionName(s.id).c_str(),
                      (s.flags & kSectionFlagRequired) ? "required" : "optional", (unsigned long long)s.offset,
                      (unsigned long long)s.size, 100.0 * double(s.size) / double(fi.fileSize));
        std::cout << buf;
        if (!fi.variables.empty() && isTreeSection(s.id)) std::cout << "  " << fi.variables[s.tree].name;
        std::cout << "\n";
    }
    printBuildStats(std::cout, st);
    printSizeBreakdown(std::cout, breakdown, fi.fileSize, voxels);
    if (!q.attributes().empty()) {
        std::cout << "attributes: " << q.attributes().size() << " described:";
        for (const AttributeInfo& u : q.attributes().entries())
            std::cout << " " << u.value << (u.name.empty() ? "" : " " + u.name) << (&u == &q.attributes().entries().back() ? "" : ",");
        std::cout << "\n";
    }
    const nlohmann::json crs = crsJson(q), extent = extentJson(q);
    if (q.georef()) {
        std::cout << "crs: ";
        if (crs.is_null())
            std::cout << "none declared";
        else
            std::cout << (crs["epsg"].is_null() ? std::string("WKT") : "EPSG:" + std::to_string(crs["epsg"].get<uint32_t>()))
                      << (crs["name"].is_string() ? ", " + crs["name"].get<std::string>() : std::string())
                      << (crs.contains("error") ? " (" + crs["error"].get<std::string>() + ")" : std::string());
        std::snprintf(buf, sizeof buf, "\nextent: x %.3f .. %.3f, y %.3f .. %.3f, z %.3f .. %.3f ", extent["x"][0].get<double>(),
                      extent["x"][1].get<double>(), extent["y"][0].get<double>(), extent["y"][1].get<double>(),
                      extent["z"][0].get<double>(), extent["z"][1].get<double>());
        const Georeference& g = *q.georef();
        std::cout << buf << g.linearUnit << (g.vertical == VerticalAxis::kUp ? " (z = elevation" : " (z = depth")
                  << (g.verticalDatum.empty() ? "" : ", " + g.verticalDatum) << ")\n";
    } else {
        std::cout << "crs: no georeference\n";
    }
    if (!q.metadata().empty()) std::cout << "metadata: " << q.metadata() << "\n";
}

}  // namespace

void registerInfo(CLI::App& app) {
    auto a = std::make_shared<InfoArgs>();
    CLI::App* cmd = addFileCommand(app, "info", "Describe a .qs file: header, sections, structure, bpv",
                                   a->file, "A .qs file (or a volume)");
    cmd->add_flag("--json", a->json, "Print JSON");
    cmd->callback([a] { run(*a); });
}

}  // namespace qs::cli
