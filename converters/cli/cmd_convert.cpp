// qs convert IN OUT: between raw (+ JSON sidecar), .qs and .vdb, in every direction, and
// to the baseline representation files (--to; see convert_formats.cpp).
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "cli.h"
#ifdef QS_HAVE_NETCDF
#include "netcdf_cli.h"
#endif
#include "qs/bench/process_memory.h"
#include "qs/convert/box_source.h"
#include "qs/convert/vtk.h"
#include "convert_formats.h"
#include "progress.h"
#include "qs/detail/parallel.h"
#include "report.h"
#include "world.h"

namespace qs::cli {

namespace {

struct ConvertArgs {
    std::string in, out;
    RawInputOptions raw;
    FormatOptions formats;
    bool verbose = false;
    unsigned threads = 0;
    bool noMerge = false, noAbsorb = false, noBricks = false;
    std::string codec = "auto";
    uint32_t block = 0;  // 0: per heightfield, the smallest
    uint32_t maxError = 0, minThickness = 0, attrTolerance = 0;
    std::vector<std::string> attrTolerances;  // --attr-tolerance: A, or NAME=T per scalar variable
    bool noMipmaps = false;
    uint32_t mipFirstLevel = MipmapOptions{}.firstLevel;
    uint32_t tile = 0;      // 0: one build of the whole volume
    unsigned workers = 0;   // tiles built at once (0: one per core)
    ProgressFlag progress;
    uint32_t vtiPiecePlanes = 0;  // .vti: z planes per piece (0: about 64 MiB of every variable)
    std::string storage = "compact";  // .qs: compact (codec 6, compressed sections) or mapped
    uint32_t compression = WriteOptions{}.compressionPreset;
    bool json = false;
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
    o.brickLeaves = !a.noBricks;
    if (a.codec == "raw")
        o.heightfields.codec = CodecChoice::kRaw;
    else if (a.codec == "block")
        o.heightfields.codec = CodecChoice::kBlock;
    else if (a.codec == "rice")
        o.heightfields.codec = CodecChoice::kRice;
    else if (a.codec == "best")
        o.heightfields.codec = CodecChoice::kBest;
    else if (a.codec != "auto")
        fail("--codec must be auto, raw, block, rice or best (got '" + a.codec + "')");
    if (a.block != 0 && a.block != 4 && a.block != 8 && a.block != 16) fail("--block must be 4, 8 or 16");
    if (a.block && a.codec == "raw") fail("--block applies to the block codec, not to --codec raw");
    o.heightfields.blockSize = a.block;
    o.lossy.maxError = a.maxError;
    o.lossy.minThickness = a.minThickness;
    o.lossy.attrTolerance = a.attrTolerance;
    if (a.mipFirstLevel > 32) fail("--mip-first-level must be at most 32");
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
    // Several NetCDF variables: each one's layout by name (source.layouts), for the export;
    // one: source.layout.
    if (!in.layoutJson.empty() && in.more.empty()) m["source"]["layout"] = nlohmann::json::parse(in.layoutJson);
    // One quantised scalar variable (no VARS to hold its step): the key readers of the
    // Python package know.
    if (in.more.empty() && (in.scaleFactor != 1.0 || in.addOffset != 0.0))
        m["quantize"] = {{"add_offset", in.addOffset}, {"scale_factor", in.scaleFactor}};
    if (!in.more.empty() && in.format == "netcdf") {
        nlohmann::json layouts = nlohmann::json::object();
        for (const VolumeInput* variable : variablesOf(in)) {
            const VolumeInput& v = *variable;
            if (!v.layoutJson.empty()) layouts[v.name] = nlohmann::json::parse(v.layoutJson);
        }
        m["source"]["layouts"] = layouts;
    }
    m["build"] = {{"merge", o.merge},
                  {"absorb_pinch_outs", o.absorbPinchOuts},
                  {"codec", a.codec},
                  {"block", o.heightfields.blockSize ? nlohmann::json(o.heightfields.blockSize) : nlohmann::json("auto")},
                  {"max_error", o.lossy.maxError},
                  {"min_thickness", o.lossy.minThickness},
                  {"attr_tolerance", o.lossy.attrTolerance},
                  {"mipmaps", a.noMipmaps ? nlohmann::json(false) : nlohmann::json({{"first_level", a.mipFirstLevel}})},
                  {"exact_max_match_points", o.exactMaxMatchPoints},
                  {"exact_max_length", o.exactMaxLength}};
    if (a.tile) m["build"]["tile"] = a.tile;
    return m.dump();
}

// The voxels of one tile of the input, for the tiled build: a .qs input decodes the
// box; a NetCDF or OpenVDB input reads the box (convert::BoxSource); a raw input reads
// it row by row with pread (no dense copy of the whole).
TileReader tileReaderFor(const ConvertArgs& a, const VolumeInput& in, std::shared_ptr<int>& rawFd) {
    const VolumeDesc desc = in.source->desc();
    const size_t bytes = attrBytes(desc.type);
    if (in.quadstack) {
        auto q = in.quadstack;
        return [q, bytes](const layout::Rect& r, void* out) {
            const Box box{r.x0, r.y0, 0, r.x0 + r.w, r.y0 + r.h, q->dims().d};
            return decodeBoxTiled(*q, box, out, size_t(box.dims().voxels() * bytes), 1);
        };
    }
    if (auto* boxes = dynamic_cast<convert::BoxSource*>(in.source.get())) {
        // NetCDF (one hyperslab a tile) and OpenVDB inputs: one read at a time (netCDF-C
        // is not thread-safe; the grid reader is parallel itself).
        auto lock = std::make_shared<std::mutex>();
        const uint32_t depth = desc.dims.d;
        return [boxes, lock, depth](const layout::Rect& r, void* out) {
            const std::lock_guard<std::mutex> hold(*lock);
            return boxes->readBox({r.x0, r.y0, 0}, {r.w, r.h, depth}, out);
        };
    }
    if (in.format != "raw") fail("--tile reads tiles from raw, .nc, .vdb or .qs inputs; convert '" + a.in + "' to one first");
    const int fd = ::open(a.in.c_str(), O_RDONLY);
    if (fd < 0) fail("cannot open '" + a.in + "': " + std::strerror(errno));
    rawFd = std::shared_ptr<int>(new int(fd), [](int* p) {
        ::close(*p);
        delete p;
    });
    const std::string path = a.in;
    return [fd, desc, bytes, path](const layout::Rect& r, void* out) {
        const Dims& d = desc.dims;
        auto* o = static_cast<uint8_t*>(out);
        for (uint32_t z = 0; z < d.d; ++z)
            for (uint32_t y = 0; y < r.h; ++y) {
                const uint64_t off = ((uint64_t(z) * d.h + r.y0 + y) * d.w + r.x0) * bytes;
                uint8_t* dst = o + ((uint64_t(z) * r.h + y) * r.w) * bytes;
                size_t n = r.w * bytes, done = 0;
                while (done < n) {
                    const ssize_t k = ::pread(fd, dst + done, n - done, off_t(off + done));
                    if (k < 0 && errno == EINTR) continue;
                    if (k <= 0)
                        return Status(ErrorCode::kIoError, "cannot read '" + path + "' at offset " +
                                                               std::to_string(off + done) +
                                                               (k == 0 ? ": unexpected end of file" : ": " + std::string(std::strerror(errno))));
                    done += size_t(k);
                }
            }
        return Status::ok();
    };
}

// Builds the QuadStack of one input variable (whole or tiled), with its attribute table,
// georeference and mipmaps; st receives the build's statistics, sbrKept (when given) the SBR.
QuadStack buildOne(const ConvertArgs& a, const BuildOptions& opt, const VolumeInput& in, BuildStats& st,
                   std::optional<Sbr>* sbrKept) {
    const auto t0 = std::chrono::steady_clock::now();
    QuadStack q;
    if (a.tile) {
        // Tiles built `workers` at a time, one thread each: the bytes depend on the
        // tile size only.
        TiledBuildOptions to;
        to.tile = a.tile;
        to.build = opt;
        to.build.threads = 1;
        to.workers = a.workers ? a.workers : detail::resolveThreads(a.threads);
        std::shared_ptr<int> rawFd;
        const TileReader reader = tileReaderFor(a, in, rawFd);
        ProgressBar bar("build", "tiles", a.progress.enabled());
        to.progress = bar.callback();
        q = unwrap(buildTiled(in.source->desc(), reader, to));
        bar.finish();
        st = summarize(q);
        st.peakMemoryBytes = bench::peakRssBytes();
        st.secondsTotal = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } else {
        SbrOptions so;
        so.threads = a.threads;
        Sbr sbr;
        if (in.quadstack) {
            // Re-encoding: the runs come straight from the tree, no dense slabs.
            ProgressBar bar("read", "columns", a.progress.enabled());
            sbr = unwrap(extractSbr(*in.quadstack, a.threads, bar.callback()));
        } else {
            ProgressBar bar("read", "voxels", a.progress.enabled());
            ProgressSlabSource src(*in.source, bar);
            sbr = unwrap(buildSbr(src, so));
        }
        const double sbrSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        q = unwrap(buildQuadStack(sbr, opt, &st));
        st.peakMemoryBytes = bench::peakRssBytes();  // of the whole conversion so far
        st.secondsSbr = sbrSeconds;
        st.secondsTotal += sbrSeconds;
        if (sbrKept) *sbrKept = std::move(sbr);
    }
    if (in.sidecar) q.setAttributes(in.sidecar->attributes);
    if (in.georef) q.setGeoref(in.georef);
    if (in.quadstack) {
        q.setAttributes(in.quadstack->attributes());
        q.setGeoref(in.quadstack->georef());
    }
    if (!a.noMipmaps) {
        MipmapOptions mo;
        mo.firstLevel = a.mipFirstLevel;
        mo.threads = a.threads;
        q.setMipmaps(unwrap(buildMipmaps(q, mo)));
        st.mipmapBytes = q.sections().mipmaps.size();
    }
    return q;
}

// Several variables (a NetCDF model, a .qs file of several): one tree each, in one file
// (format 1.1, VARS); one line for the file, then one per variable with its bytes.
WriteOptions writeOptionsFrom(const ConvertArgs& a) {
    WriteOptions w;
    if (a.storage == "compact")
        w.storage = WriteOptions::Storage::kCompact;
    else if (a.storage != "mapped")
        fail("--storage must be compact or mapped (got '" + a.storage + "')");
    if (a.compression > 9) fail("--compression must be 0 to 9 (got " + std::to_string(a.compression) + ")");
    w.compressionPreset = a.compression;
    w.threads = a.threads;
    return w;
}

void writeVariables(const ConvertArgs& a, const BuildOptions& opt, const VolumeInput& in) {
    Dataset ds;
    std::vector<BuildStats> stats;
    for (const VolumeInput* variable : variablesOf(in)) {
        const VolumeInput& v = *variable;
        BuildStats st;
        Variable var;
        var.name = v.name;
        var.units = v.units;
        var.scaleFactor = v.scaleFactor;
        var.addOffset = v.addOffset;
        var.data = buildOne(a, opt, v, st, nullptr);
        if (a.verbose) {
            std::cout << "variable " << v.name << ":\n";
            printBuildStats(std::cout, st);
        }
        stats.push_back(st);
        ds.variables.push_back(std::move(var));
    }
    ds.georef = ds.variables[0].data.georef();
    if (in.quadstack) ds.georef = in.quadstack->georef();
    ds.metadata = buildMetadata(a, opt, in);
    if (in.dataset) {
        // A .qs input keeps its metadata's source (the NetCDF layouts among it).
        nlohmann::json m = nlohmann::json::parse(ds.metadata);
        const nlohmann::json old = nlohmann::json::parse(in.dataset->metadata, nullptr, false);
        if (old.is_object() && old.contains("source")) m["source"] = old["source"];
        ds.metadata = m.dump();
    }
    check(writeFile(ds, a.out, writeOptionsFrom(a)));
    FileInfo fi;
    unwrap(readFile(a.out, {}, &fi));
    const Dims d = ds.variables[0].data.dims();
    const uint64_t voxels = d.voxels();
    std::cout << "wrote " << a.out << ": " << d.w << "x" << d.h << "x" << d.d << ", " << ds.variables.size()
              << " variables, " << humanBytes(fi.fileSize) << " (" << formatBpv(fi.fileSize, voxels) << " bpv)\n";
    for (size_t k = 0; k < ds.variables.size(); ++k) {
        const uint64_t bytes = variableBytes(fi, uint32_t(k));
        const Variable& v = ds.variables[k];
        std::cout << "  " << v.name << ": " << attrTypeName(v.data.type()) << ", " << bytes << " bytes ("
                  << formatBpv(bytes, voxels) << " bpv)" << (stats[k].lossy.lossy ? ", lossy" : "") << "\n";
    }
}

// --attr-tolerance: a whole number merges attribute values within it (every variable);
// NAME=T quantises the NetCDF variable NAME (a scalar field such as a probability) to
// steps of 2T, every value within T (into RawInputOptions::tolerances).
void parseTolerances(ConvertArgs& a) {
    for (const std::string& t : a.attrTolerances) {
        const size_t eq = t.find('=');
        if (eq == std::string::npos) {
            try {
                size_t used = 0;
                const unsigned long v = std::stoul(t, &used);
                if (used != t.size() || v > 0xFFFFFFFFul) throw std::invalid_argument(t);
                a.attrTolerance = uint32_t(v);
            } catch (const std::exception&) {
                fail("--attr-tolerance: '" + t + "' is neither a whole number nor NAME=T");
            }
            continue;
        }
        const std::string name = t.substr(0, eq);
        char* end = nullptr;
        const double v = std::strtod(t.c_str() + eq + 1, &end);
        if (name.empty() || end == t.c_str() + eq + 1 || *end || !(v > 0) || !std::isfinite(v))
            fail("--attr-tolerance: '" + t + "' needs NAME=T with a positive number T");
        a.raw.tolerances[name] = v;
    }
}

// The name of a variable for formats that name arrays: its own, else the one the .qs file's
// metadata gives its import (source.layout.variable or source.variable), else "quadstack"
// (what QuadStack.to_pyvista() and to_xarray() call it).
std::string arrayName(const VolumeInput& v) {
    if (!v.name.empty()) return v.name;
    if (v.quadstack) {
        const nlohmann::json meta = nlohmann::json::parse(v.quadstack->metadata(), nullptr, false);
        if (meta.is_object() && meta.contains("source") && meta["source"].is_object()) {
            const nlohmann::json& src = meta["source"];
            if (src.contains("layout") && src["layout"].is_object() && src["layout"].contains("variable") &&
                src["layout"]["variable"].is_string() && !src["layout"]["variable"].get<std::string>().empty())
                return src["layout"]["variable"].get<std::string>();
            if (src.contains("variable") && src["variable"].is_string() && !src["variable"].get<std::string>().empty())
                return src["variable"].get<std::string>();
        }
    }
    return "quadstack";
}

// OUT.vti: every variable of the input as a cell array of one VTK ImageData, streamed slab
// by slab (qs/convert/vtk.h).
void writeVtiOutput(const VolumeInput& in, const std::string& out, unsigned threads, uint32_t piecePlanes,
                    bool progress) {
    const std::optional<Georeference> georef = outputGeoref(in);
    std::vector<convert::VtkVariable> vars;
    for (const VolumeInput* variable : variablesOf(in)) {
        const VolumeInput& v = *variable;
        convert::VtkVariable o;
        o.source = v.source.get();
        o.name = arrayName(v);
        o.units = v.units;
        o.scaleFactor = v.scaleFactor;
        o.addOffset = v.addOffset;
        if (v.sidecar) o.attributes = v.sidecar->attributes;
        if (v.quadstack) o.attributes = v.quadstack->attributes();
        vars.push_back(std::move(o));
    }
    convert::VtkImageOptions o;
    o.threads = threads;
    o.piecePlanes = piecePlanes;
    {
        ProgressBar bar("vti", "voxels", progress);
        o.progress = bar.callback();
        check(convert::writeVtkImage(out, vars, georef, o));
    }
    const Dims& d = in.source->desc().dims;
    std::cout << "wrote " << out << ": " << d.w << "x" << d.h << "x" << d.d << " VTK ImageData, "
              << humanBytes(std::filesystem::file_size(out)) << ", cell arrays:";
    for (const auto& v : vars) std::cout << " " << v.name;
    std::cout << "\n";
}

void run(ConvertArgs& a) {
    parseTolerances(a);
    (void)writeOptionsFrom(a);  // --storage and --compression checked before any work
    {
        // Writing over the input would replace what is being read: refuse (also through
        // links and different spellings of the path).
        std::error_code ec;
        if (std::filesystem::exists(a.out, ec) && std::filesystem::equivalent(a.in, a.out, ec))
            fail("output '" + a.out + "' is the input file: write to another path");
    }
    VolumeInput in = openVolume(a.in, a.raw, a.formats.vdb);
    if (in.georef) check(checkGeoref(*in.georef).withContext("georeference of '" + a.in + "': "));
    const std::string outExt = extensionOf(a.out);
    // Several variables go into a .qs, a .nc or a .vti; any other output holds one.
    if (!in.more.empty() && outExt != ".qs" && outExt != ".nc" && outExt != ".vti")
        fail("'" + a.in + "' has " + std::to_string(in.more.size() + 1) + " variables and '" + a.out +
             "' holds one: choose it with --var NAME");
    if (writeOtherFormat(a.out, in, a.formats, a.threads, a.verbose)) return;
    if (outExt == ".qs") {
        const BuildOptions opt = buildOptionsFrom(a);
        if (!in.more.empty()) return writeVariables(a, opt, in);
        BuildStats st;
        std::optional<Sbr> sbrKept;  // for -v
        QuadStack q = buildOne(a, opt, in, st, a.verbose ? &sbrKept : nullptr);
        q.setMetadata(buildMetadata(a, opt, in));
        check(writeFile(q, a.out, writeOptionsFrom(a)));
        const uint64_t fileBytes = std::filesystem::file_size(a.out);
        if (a.verbose) {
            printBuildStats(std::cout, st);
            if (sbrKept)
                std::cout << "sbr: " << sbrKept->totalRuns() << " runs, " << humanBytes(sbrKept->compactBytes())
                          << " compact (" << formatBpv(sbrKept->compactBytes(), st.voxels) << " bpv)\n";
            printSizeBreakdown(std::cout, unwrap(sizeBreakdown(q)), fileBytes, st.voxels);
        }
        std::cout << "wrote " << a.out << ": " << q.dims().w << "x" << q.dims().h << "x" << q.dims().d << " "
                  << attrTypeName(q.type()) << ", " << humanBytes(fileBytes) << " (" << formatBpv(fileBytes, st.voxels)
                  << " bpv; core sections " << formatBpv(st.totalBytes, st.voxels) << " bpv"
                  << (st.mipmapBytes ? ", mipmaps " + formatBpv(st.mipmapBytes, st.voxels) + " bpv" : std::string())
                  << ")" << (st.lossy.lossy ? ", lossy" : "") << "\n";
        return;
    }
    if (outExt == ".raw" || outExt == ".bin" || outExt.empty()) {
        // Streamed slab by slab: memory is one slab whatever the volume.
        {
            ProgressBar bar("write", "voxels", a.progress.enabled());
            ProgressSlabSource src(*in.source, bar);
            check(convert::writeRaw(a.out, src));
        }
        convert::RawSidecar sc;
        if (in.sidecar) sc = *in.sidecar;
        sc.desc = in.source->desc();
        if (in.quadstack) sc.attributes = in.quadstack->attributes();
        check(convert::writeSidecar(a.out + ".json", sc));
        std::cout << "wrote " << a.out << " (" << humanBytes(sc.desc.dims.voxels() * attrBytes(sc.desc.type))
                  << ") and " << a.out << ".json\n";
        return;
    }
    if (outExt == ".vti") return writeVtiOutput(in, a.out, a.threads, a.vtiPiecePlanes, a.progress.enabled());
#ifdef QS_HAVE_NETCDF
    if (outExt == ".nc") return writeNetcdfOutput(in, a.out, a.progress.enabled());
#else
    if (outExt == ".nc") fail("output '" + a.out + "': NetCDF files need netCDF, and this qs was " QS_NETCDF_ABSENT);
#endif
    fail("unsupported output format '" + outExt + "' for '" + a.out + "' (expected .qs, .raw, .vdb, .nc or .vti, or --to NAME)");
}

}  // namespace

void registerConvert(CLI::App& app) {
    auto a = std::make_shared<ConvertArgs>();
    CLI::App* cmd = app.add_subcommand(
        "convert", "Convert between raw (+JSON sidecar), .qs, .vdb and .nc; write VTK .vti and baselines (--to)");
    cmd->add_option("IN", a->in,
                    "Input: .qs, .vdb, .nc (CF NetCDF, --var), a baseline file, or raw with a sidecar IN.json (or "
                    "--dims/--type)")
        ->required();
    cmd->add_option("OUT", a->out, "Output: .qs, .vdb, .nc (NetCDF-4), .vti (VTK ImageData, every variable a cell array), or .raw (a .raw.json sidecar is written beside it)")
        ->required();
    a->raw.add(cmd);
    addFormatOptions(cmd, a->formats);
    cmd->add_flag("-v,--verbose", a->verbose, "Print build statistics");
    addThreads(cmd, a->threads);
    cmd->add_flag("--no-merge", a->noMerge, "Skip the bottom-up merge (subdivision only)");
    cmd->add_flag("--no-absorb", a->noAbsorb, "Do not absorb pinch-outs as zero-thickness intervals");
    cmd->add_flag("--no-bricks", a->noBricks,
                  "Do not replace subtrees by brick leaves where their voxels block-coded are smaller (brick "
                  "leaves make a format 1.1 file, which the GL ray caster does not render yet)");
    cmd->add_option("--codec", a->codec,
                    "Heightfield codec: auto (per heightfield the smallest of raw and block), raw, block, rice "
                    "(format 1.1) or best (the smallest of all, format 1.1 where rice is chosen)")
        ->default_val("auto");
    cmd->add_option("--block", a->block,
                    "Block size of the block and rice codecs: 4, 8 or 16 (default: per heightfield the smallest)");
    cmd->add_option("--max-error", a->maxError,
                    "Lossy heights: move every layer top by at most E voxels (tops stay ordered; 0: lossless)")
        ->default_val(0);
    cmd->add_option("--min-thickness", a->minThickness,
                    "Lossy: fold runs thinner than T voxels into their neighbours (0: off)")
        ->default_val(0);
    cmd->add_option("--attr-tolerance", a->attrTolerances,
                    "Lossy: A (a whole number): merge attribute values within A of each other (0: off); NAME=T "
                    "(repeatable): store the NetCDF scalar variable NAME (floats such as probabilities) as codes "
                    "in steps of 2T from its minimum, every value within T (Scale_Factor 2T, Add_Offset the "
                    "minimum); a float variable without one is refused");
    cmd->add_flag("--no-mipmaps", a->noMipmaps, "Do not store the min-max mipmaps (readers can build them on load)");
    cmd->add_option("--mip-first-level", a->mipFirstLevel,
                    "log2 of the footprint of the finest mipmap level (1: 2x2, 2: 4x4, ...)")
        ->default_val(MipmapOptions{}.firstLevel);
    cmd->add_option("--tile", a->tile,
                    "Tiled build: tiles of at most N columns a side (a power of two, e.g. 1024), built "
                    "independently and assembled; the bytes depend on N only, not on threads or workers")
        ->default_val(0);
    cmd->add_option("--workers", a->workers, "Tiled build: tiles built at once (0: --threads)")->default_val(0);
    cmd->add_option("--vti-piece-planes", a->vtiPiecePlanes,
                    "OUT.vti: z planes per ImageData piece, the slab held in memory (0: about 64 MiB of all variables)")
        ->default_val(0);
    cmd->add_option("--storage", a->storage,
                    "OUT.qs: compact (heightfields as prediction residuals, sections LZMA2-compressed where "
                    "smaller; decoded at load; format 1.1) or mapped (the in-memory arrays verbatim, queried in "
                    "place from a mapping)")
        ->default_val("compact");
    cmd->add_option("--compression", a->compression,
                    "--storage compact: the LZMA2 preset, 0 (fastest) to 9 (smallest)")
        ->default_val(WriteOptions{}.compressionPreset);
    addProgressFlags(cmd, a->progress);
    cmd->add_flag("--json", a->json,
                  "Print JSON: {input, output, format, dims, type, nodata, bytes, crs, log} instead of the text");
    cmd->callback([a] {
        if (!a->json) return run(*a);
        const std::string log = captureStdout([&] { run(*a); });
        nlohmann::json lines = nlohmann::json::array();
        std::istringstream ls(log);
        for (std::string line; std::getline(ls, line);)
            if (!line.empty()) lines.push_back(line);
        // What was written, read back from the output where it is a volume this tool opens.
        nlohmann::json j = {{"input", a->in}, {"output", a->out}, {"log", lines}};
        std::error_code ec;
        const auto bytes = std::filesystem::file_size(a->out, ec);
        j["bytes"] = ec ? nlohmann::json(nullptr) : nlohmann::json(uint64_t(bytes));
        try {
            const VolumeInput out = openVolume(a->out, {}, a->formats.vdb);
            const VolumeDesc& d = out.source->desc();
            j["format"] = out.format;
            j["dims"] = {d.dims.w, d.dims.h, d.dims.d};
            j["type"] = std::string(attrTypeName(d.type));
            j["nodata"] = d.nodata ? nlohmann::json(*d.nodata) : nlohmann::json(nullptr);
            j["crs"] = out.quadstack ? crsJson(*out.quadstack) : nlohmann::json(nullptr);
            if (!out.more.empty()) {
                nlohmann::json names = {out.name};
                for (const VolumeInput& v : out.more) names.push_back(v.name);
                j["variables"] = names;
            }
        } catch (const CliError&) {
            // A format this tool writes but does not read: its name.
            j["format"] = !a->formats.to.empty()          ? nlohmann::json(a->formats.to)
                          : extensionOf(a->out) == ".vti" ? nlohmann::json("vti")
                                                          : nlohmann::json(nullptr);
        }
        std::cout << j.dump(2) << "\n";
    });
}

}  // namespace qs::cli
