#include "cli.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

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
    cmd->add_option("--var", variable, "NetCDF input: the 3D variable to read (default: the only one)");
    cmd->add_option("--max-voxels-per-byte", netcdfMaxVoxelsPerByte,
                    "NetCDF input: most values declared per byte of the file (default 4096; refuses a small file that "
                    "declares a huge variable)");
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

QuadStack openQuadStack(const std::string& path, bool verify) {
    check(checkRegularFile(path, "input"));  // a FIFO would block the open (readFile checks too)
    ReadOptions ro;
    ro.verifyChecksums = verify;
    return unwrap(readFile(path, ro));
}

VolumeInput openVolume(const std::string& path, const RawInputOptions& raw, const VdbOptions& vdb) {
    VolumeInput in;
    const std::string ext = extensionOf(path);
    if (!std::filesystem::exists(path)) fail("input '" + path + "' does not exist");
    // Before anything reads it: a FIFO would block the first read (or open) forever.
    check(checkRegularFile(path, "input"));
    if (ext == ".qs") {
        in.quadstack = std::make_shared<const QuadStack>(openQuadStack(path));
        in.source = std::make_unique<QuadStackSlabSource>(in.quadstack);
        in.format = "qs";
        return in;
    }
#ifndef QS_CLI_CORE
#ifdef QS_HAVE_NETCDF
    if (ext == ".nc") return openNetcdf(path, raw.variable, raw.netcdfMaxVoxelsPerByte);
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
