// qs convert IN OUT: between raw (+ JSON sidecar) and .qs, in every direction.
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "netcdf_cli.h"
#include "report.h"

namespace qs::cli {

namespace {

struct ConvertArgs {
    std::string in, out;
    RawInputOptions raw;
    bool verbose = false;
    unsigned threads = 0;
    bool noMerge = false, noAbsorb = false;
    std::string codec = "auto";
    uint32_t block = 8;
};

// Creation time: SOURCE_DATE_EPOCH when set (reproducible output), else now.
std::string creationTime() {
    std::time_t t = std::time(nullptr);
    if (const char* e = std::getenv("SOURCE_DATE_EPOCH")) t = std::time_t(std::strtoll(e, nullptr, 10));
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return buf;
}

BuildOptions buildOptionsFrom(const ConvertArgs& a) {
    BuildOptions o;
    o.threads = a.threads;
    o.merge = !a.noMerge;
    o.absorbPinchOuts = !a.noAbsorb;
    if (a.codec == "raw")
        o.heightfields.codec = CodecChoice::kRaw;
    else if (a.codec == "block")
        o.heightfields.codec = CodecChoice::kBlock;
    else if (a.codec != "auto")
        fail("--codec must be auto, raw or block (got '" + a.codec + "')");
    if (a.block != 4 && a.block != 8 && a.block != 16) fail("--block must be 4, 8 or 16");
    o.heightfields.blockSize = a.block;
    return o;
}

std::string buildMetadata(const ConvertArgs& a, const BuildOptions& o, const VolumeInput& in) {
    nlohmann::json m;
    m["creator"] = std::string("qs ") + kVersionString;
    m["created"] = creationTime();
    m["source"] = {{"file", a.in}, {"format", in.format}};
    if (in.sidecar && !in.sidecar->family.empty()) {
        m["source"]["family"] = in.sidecar->family;
        if (in.sidecar->seed) m["source"]["seed"] = *in.sidecar->seed;
        m["source"]["generator_version"] = in.sidecar->generatorVersion;
    }
    if (in.sidecar) m["voxel_size"] = in.sidecar->voxelSize;
    if (!in.layoutJson.empty()) m["source"]["layout"] = nlohmann::json::parse(in.layoutJson);
    m["build"] = {{"merge", o.merge},
                  {"absorb_pinch_outs", o.absorbPinchOuts},
                  {"codec", a.codec},
                  {"block", o.heightfields.blockSize},
                  {"exact_max_match_points", o.exactMaxMatchPoints},
                  {"exact_max_length", o.exactMaxLength}};
    return m.dump();
}

void run(const ConvertArgs& a) {
    VolumeInput in = openVolume(a.in, a.raw);
    const std::string outExt = extensionOf(a.out);
    if (outExt == ".qs") {
        const BuildOptions opt = buildOptionsFrom(a);
        const auto t0 = std::chrono::steady_clock::now();
        SbrOptions so;
        so.threads = a.threads;
        Sbr sbr = unwrap(buildSbr(*in.source, so));
        const double sbrSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        BuildStats st;
        QuadStack q = unwrap(buildQuadStack(sbr, opt, &st));
        st.secondsSbr = sbrSeconds;
        st.secondsTotal += sbrSeconds;
        if (in.sidecar) q.setAttributes(in.sidecar->attributes);
        if (in.georef) q.setGeoref(in.georef);
        if (in.quadstack) {
            q.setAttributes(in.quadstack->attributes());
            q.setGeoref(in.quadstack->georef());
        }
        q.setMetadata(buildMetadata(a, opt, in));
        check(writeFile(q, a.out));
        if (a.verbose) {
            printBuildStats(std::cout, st);
            std::cout << "sbr: " << sbr.totalRuns() << " runs, " << humanBytes(sbr.compactBytes()) << " compact ("
                      << formatBpv(sbr.compactBytes(), st.voxels) << " bpv)\n";
        }
        std::cout << "wrote " << a.out << ": " << q.dims().w << "x" << q.dims().h << "x" << q.dims().d << " "
                  << attrTypeName(q.type()) << ", " << humanBytes(st.totalBytes) << " ("
                  << formatBpv(st.totalBytes, st.voxels) << " bpv)\n";
        return;
    }
    if (outExt == ".raw" || outExt == ".bin" || outExt.empty()) {
        Volume v = unwrap(readAll(*in.source));
        check(convert::writeRaw(a.out, v.view()));
        convert::RawSidecar sc;
        if (in.sidecar) sc = *in.sidecar;
        sc.desc = v.desc();
        if (in.quadstack) sc.attributes = in.quadstack->attributes();
        check(convert::writeSidecar(a.out + ".json", sc));
        std::cout << "wrote " << a.out << " (" << humanBytes(v.byteSize()) << ") and " << a.out << ".json\n";
        return;
    }
    if (outExt == ".nc") return writeNetcdfOutput(in, a.out);
    fail("unsupported output format '" + outExt + "' for '" + a.out + "' (expected .qs, .raw or .nc)");
}

}  // namespace

void registerConvert(CLI::App& app) {
    auto a = std::make_shared<ConvertArgs>();
    CLI::App* cmd = app.add_subcommand("convert", "Convert between raw (+JSON sidecar) and .qs");
    cmd->add_option("IN", a->in, "Input: .qs, .nc (CF NetCDF, --var), or raw with a sidecar IN.json (or --dims/--type)")->required();
    cmd->add_option("OUT", a->out, "Output: .qs, .nc (NetCDF-4), or .raw (a .raw.json sidecar is written beside it)")->required();
    a->raw.add(cmd);
    cmd->add_flag("-v,--verbose", a->verbose, "Print build statistics");
    addThreads(cmd, a->threads);
    cmd->add_flag("--no-merge", a->noMerge, "Skip the bottom-up merge (subdivision only)");
    cmd->add_flag("--no-absorb", a->noAbsorb, "Do not absorb pinch-outs as zero-thickness intervals");
    cmd->add_option("--codec", a->codec, "Heightfield codec: auto, raw or block")->default_val("auto");
    cmd->add_option("--block", a->block, "Block size of the block codec: 4, 8 or 16")->default_val(8);
    cmd->callback([a] { run(*a); });
}

}  // namespace qs::cli
