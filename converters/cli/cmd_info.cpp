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
    // Structure and breakdown of every variable (of variable 0 alone in a file without VARS).
    struct Report {
        std::string name;
        QuadStack q;
        SizeBreakdown breakdown;
        BuildStats st;
    };
    auto report = [](std::string name, QuadStack qv) {
        Report r{std::move(name), std::move(qv), {}, {}};
        r.breakdown = unwrap(sizeBreakdown(r.q));
        r.st = summarize(r.q);
        std::copy(std::begin(r.breakdown.codecCount), std::end(r.breakdown.codecCount), r.st.codecCount);
        std::copy(std::begin(r.breakdown.blockSizeCount), std::end(r.breakdown.blockSizeCount), r.st.blockSizeCount);
        r.st.mipmapBytes = r.breakdown.mipmaps;
        return r;
    };
    std::vector<Report> reports;
    reports.push_back(report(fi.variables.empty() ? std::string() : fi.variables[0].name, q));
    for (size_t i = 1; i < fi.variables.size(); ++i) {
        ReadOptions rv = ro;
        rv.variable = fi.variables[i].name;
        reports.push_back(report(fi.variables[i].name, unwrap(readFile(a.file, rv))));
    }
    const SizeBreakdown& breakdown = reports[0].breakdown;
    const BuildStats& st = reports[0].st;
    uint64_t memoryBytes = 0;
    for (const Report& r : reports) memoryBytes += r.st.totalBytes;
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
        j["bpv_memory"] = double(memoryBytes) * 8.0 / double(voxels);
        nlohmann::json secs = nlohmann::json::array();
        for (const auto& s : fi.sections)
            secs.push_back({{"id", sectionName(s.id)},
                            {"tree_index", s.tree},
                            {"required", bool(s.flags & kSectionFlagRequired)},
                            {"offset", s.offset},
                            {"size", s.size},
                            {"share", double(s.size) / double(fi.fileSize)},
                            {"checksum", s.checksum},
                            {"compressed", s.uncompressedSize != 0},
                            {"uncompressed_size", s.uncompressedSize ? s.uncompressedSize : s.size}});
        j["sections"] = secs;
        j["storage"] = fi.features & (kFeatureCompressed | kFeatureCodec6) ? "compact" : "mapped";
        nlohmann::json vars = nlohmann::json::array();
        for (size_t i = 0; i < fi.variables.size(); ++i) {
            const VariableInfo& v = fi.variables[i];
            const Report& r = reports[i];
            vars.push_back({{"name", v.name},
                            {"type", std::string(attrTypeName(v.type))},
                            {"nodata", v.nodata ? nlohmann::json(*v.nodata) : nlohmann::json(nullptr)},
                            {"units", v.units},
                            {"scale_factor", v.scaleFactor},
                            {"add_offset", v.addOffset},
                            {"tree_index", v.tree},
                            {"bytes", variableBytes(fi, v.tree)},
                            {"structure", buildStatsJson(r.st)},
                            {"breakdown", sizeBreakdownJson(r.breakdown)},
                            {"attributes", r.q.attributes().size()},
                            {"attribute_table", unitsJson(r.q)}});
        }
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
                            {"bytes", variableBytes(fi, 0)},
                            {"structure", buildStatsJson(st)},
                            {"breakdown", sizeBreakdownJson(breakdown)},
                            {"attributes", q.attributes().size()},
                            {"attribute_table", unitsJson(q)}});
        j["variables"] = vars;
        // Variable 0's, as in a file of one variable (every variable's: "variables").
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
    // Dense and in memory: every variable of a file of several.
    uint64_t denseBytesPerVoxel = fi.variables.empty() ? attrBytes(q.type()) : 0;
    for (const VariableInfo& v : fi.variables) denseBytesPerVoxel += attrBytes(v.type);
    std::snprintf(buf, sizeof buf, "size: %s bpv on disk, %s bpv in memory (dense %u bpv: %.1fx smaller)\n",
                  formatBpv(fi.fileSize, voxels).c_str(), formatBpv(memoryBytes, voxels).c_str(),
                  unsigned(denseBytesPerVoxel * 8), double(voxels * denseBytesPerVoxel) / double(fi.fileSize));
    std::cout << buf;
    if (!fi.variables.empty()) {
        // A file of several variables: each with its type, units and bytes; its structure
        // and attributes follow the sections.
        std::cout << "variables: " << fi.variables.size() << "\n";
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
        if (s.uncompressedSize) std::cout << "  LZMA2, " << s.uncompressedSize << " bytes decompressed";
        if (!fi.variables.empty() && isTreeSection(s.id)) std::cout << "  " << fi.variables[s.tree].name;
        std::cout << "\n";
    }
    if (fi.features & (kFeatureCompressed | kFeatureCodec6))
        std::cout << "storage: compact (heightfields stored as prediction residuals, sections LZMA2-compressed; "
                     "decoded at load into the layout below)\n";
    for (const Report& r : reports) {
        if (reports.size() > 1 || !r.name.empty()) std::cout << "variable " << r.name << ":\n";
        printBuildStats(std::cout, r.st);
        // The whole file's line once, after the last variable's breakdown.
        printSizeBreakdown(std::cout, r.breakdown, &r == &reports.back() ? fi.fileSize : 0, voxels);
        if (!r.q.attributes().empty()) {
            std::cout << "attributes: " << r.q.attributes().size() << " described:";
            for (const AttributeInfo& u : r.q.attributes().entries())
                std::cout << " " << u.value << (u.name.empty() ? "" : " " + u.name)
                          << (&u == &r.q.attributes().entries().back() ? "" : ",");
            std::cout << "\n";
        }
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
