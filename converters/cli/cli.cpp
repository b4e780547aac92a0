#include "cli.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#ifndef QS_CLI_CORE
#include "convert_formats.h"
#ifdef QS_HAVE_NETCDF
#include "netcdf_cli.h"
#endif
#endif

namespace qs::cli {


void RawInputOptions::add(CLI::App* cmd) {
    cmd->add_option("--dims", dims, "Raw input dimensions W H D (voxels), when there is no sidecar")->expected(3);
    cmd->add_option("--type", type,
                    "Attribute type u8, u16 or u32: of a raw input, or of a .vdb grid's values (quantized: default "
                    "u16; integer: default the smallest that holds them)");
    cmd->add_option("--nodata", nodata, "Raw input nodata value");
    addVariablesOption(cmd, variables);
    cmd->add_option("--max-voxels-per-byte", netcdfMaxVoxelsPerByte,
                    "NetCDF input: most values declared per byte of the file (default 4096; refuses a small file that "
                    "declares a huge variable)");
}

std::vector<const VolumeInput*> variablesOf(const VolumeInput& in) {
    std::vector<const VolumeInput*> out{&in};
    for (const VolumeInput& v : in.more) out.push_back(&v);
    return out;
}

std::optional<Georeference> outputGeoref(const VolumeInput& in) {
    return in.quadstack ? in.quadstack->georef() : in.georef;
}

std::string extensionOf(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

CLI::App* addFileCommand(CLI::App& app, const std::string& name, const std::string& description, std::string& file,
                         const std::string& fileHelp) {
    CLI::App* cmd = app.add_subcommand(name, description);
    cmd->add_option("FILE", file, fileHelp)->required();
    return cmd;
}

void addThreads(CLI::App* cmd, unsigned& threads) {
    cmd->add_option("--threads", threads, "Worker threads (0: all cores)")->default_val(0);
}

std::string humanBytes(uint64_t b) {
    char buf[64];
    if (b < 10000)
        std::snprintf(buf, sizeof buf, "%llu B", (unsigned long long)b);
    else if (b < 10000000)
        std::snprintf(buf, sizeof buf, "%.1f KB", b / 1e3);
    else if (b < 10000000000ull)
        std::snprintf(buf, sizeof buf, "%.2f MB", b / 1e6);
    else
        std::snprintf(buf, sizeof buf, "%.2f GB", b / 1e9);
    return buf;
}

QuadStack openQuadStack(const std::string& path, bool verify, const std::string& variable) {
    check(checkRegularFile(path, "input"));  // a FIFO would block the open (readFile checks too)
    ReadOptions ro;
    ro.verifyChecksums = verify;
    ro.variable = variable;
    FileInfo info;
    QuadStack q = unwrap(readFile(path, ro, &info));
    // Never a silent choice: a file of several variables read without --var says which.
    if (variable.empty() && info.variables.size() > 1) {
        std::string names;
        for (const VariableInfo& v : info.variables) names += (names.empty() ? "" : ", ") + v.name;
        std::cerr << "qs: note: '" << path << "' holds " << info.variables.size() << " variables (" << names
                  << "); using '" << info.variables[0].name << "' (choose one with --var NAME)\n";
    }
    return q;
}

void addVariableOption(CLI::App* cmd, std::string& variable) {
    cmd->add_option("--var", variable, "In a file of several variables, the one to use (default: the first)");
}

void addVariablesOption(CLI::App* cmd, std::vector<std::string>& names) {
    cmd->add_option("--var", names,
                    "Variables to use, NAME[,NAME...] or repeated (default: every variable; NetCDF inputs: every 3D "
                    "variable on the grid)")
        ->delimiter(',');
}

bool isTreeSection(uint32_t id) {
    return id == kSectionTree || id == kSectionGstacks || id == kSectionHfDirectory || id == kSectionHfData ||
           id == kSectionPalette || id == kSectionMipmaps || id == kSectionAttributes;
}

uint64_t variableBytes(const FileInfo& info, uint32_t tree) {
    uint64_t bytes = 0;
    for (const SectionInfo& s : info.sections)
        if (s.tree == tree && isTreeSection(s.id)) bytes += s.size;
    return bytes;
}

OpenedVariables openVariables(const std::string& path, const std::vector<std::string>& names) {
    check(checkRegularFile(path, "input"));
    OpenedVariables o{unwrap(readDataset(path)), {}};
    if (names.empty())
        for (size_t i = 0; i < o.dataset.variables.size(); ++i) o.picked.push_back(i);
    for (const std::string& n : names) {
        auto i = o.dataset.indexOf(n);
        if (!i) fail(i.status().withContext("'" + path + "': "));
        o.picked.push_back(*i);
    }
    return o;
}

VolumeInput openVolume(const std::string& path, const RawInputOptions& raw, const VdbOptions& vdb) {
    VolumeInput in;
    const std::string ext = extensionOf(path);
    if (!std::filesystem::exists(path)) fail("input '" + path + "' does not exist");
    // Before anything reads it: a FIFO would block the first read (or open) forever.
    check(checkRegularFile(path, "input"));
    if (ext == ".qs") {
        OpenedVariables o = openVariables(path, raw.variables);
        auto ds = std::make_shared<const Dataset>(std::move(o.dataset));
        for (size_t k = 0; k < o.picked.size(); ++k) {
            const Variable& v = ds->variables[o.picked[k]];
            VolumeInput& vi = k == 0 ? in : in.more.emplace_back();
            vi.quadstack = std::make_shared<const QuadStack>(v.data);
            vi.source = std::make_unique<QuadStackSlabSource>(vi.quadstack);
            vi.format = "qs";
            vi.name = v.name;
            vi.units = v.units;
            vi.scaleFactor = v.scaleFactor;
            vi.addOffset = v.addOffset;
            vi.dataset = ds;
        }
        return in;
    }
#ifndef QS_CLI_CORE
#ifdef QS_HAVE_NETCDF
    if (ext == ".nc") return openNetcdf(path, raw.variables, raw.netcdfMaxVoxelsPerByte, raw.tolerances);
#else
    if (ext == ".nc") fail("input '" + path + "': NetCDF files need netCDF, and this qs was " QS_NETCDF_ABSENT);
#endif
    if (openOtherFormat(path, raw, vdb, in)) return in;
#else
    (void)vdb;
#endif
    // Raw: the options win over the sidecar; one of the two must give dims and type.
    convert::RawSidecar sc;
    const std::string sidecar = convert::sidecarPathFor(path);
    const bool haveSidecar = std::filesystem::exists(sidecar);
    if (haveSidecar) sc = unwrap(convert::readSidecar(sidecar));
    if (!raw.dims.empty()) {
        if (raw.dims.size() != 3) fail("--dims needs three values W H D");
        sc.desc.dims = {raw.dims[0], raw.dims[1], raw.dims[2]};
    }
    if (!raw.type.empty()) sc.desc.type = unwrap(parseAttrType(raw.type));
    if (raw.nodata) sc.desc.nodata = raw.nodata;
    if (!haveSidecar && (raw.dims.empty() || raw.type.empty()))
        fail("raw input '" + path + "' has no sidecar (" + sidecar + "): give --dims W H D and --type u8|u16|u32");
    check(checkDims(sc.desc.dims, sc.desc.type));
    // What the .qs reader would refuse is refused here, before any work (a nodata or an
    // attribute value that does not fit the type).
    check(checkNodata(sc.desc.nodata, sc.desc.type).withContext(raw.nodata ? "--nodata: " : "sidecar '" + sidecar + "': "));
    check(checkAttributeTable(sc.attributes, sc.desc.type).withContext("sidecar '" + sidecar + "': "));
    in.source = unwrap(convert::RawFileSource::open(path, sc.desc));
    in.sidecar = sc;
    in.format = "raw";
    return in;
}

}  // namespace qs::cli
