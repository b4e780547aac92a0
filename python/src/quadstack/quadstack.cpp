// quadstack._core: the Core object (a QuadStack): build, open, save, properties,
// statistics and validation.
#include "qs/bench/process_memory.h"
#include "bindings.h"

namespace qspy {

namespace {

struct BuildArgs {
    std::string codec = "auto";
    uint32_t blockSize = 0;
    uint32_t maxError = 0, minThickness = 0, attrTolerance = 0;
    bool merge = true, absorbPinchOuts = true, bricks = true;
    std::optional<uint32_t> nodata;
    bool mipmaps = true;
    uint32_t mipFirstLevel = qs::MipmapOptions{}.firstLevel;
    unsigned threads = 0;
};

qs::BuildOptions buildOptions(const BuildArgs& a) {
    qs::BuildOptions o;
    o.threads = a.threads;
    o.merge = a.merge;
    o.absorbPinchOuts = a.absorbPinchOuts;
    o.brickLeaves = a.bricks;
    if (a.codec == "raw")
        o.heightfields.codec = qs::CodecChoice::kRaw;
    else if (a.codec == "block")
        o.heightfields.codec = qs::CodecChoice::kBlock;
    else if (a.codec == "rice")
        o.heightfields.codec = qs::CodecChoice::kRice;
    else if (a.codec == "best")
        o.heightfields.codec = qs::CodecChoice::kBest;
    else if (a.codec != "auto")
        fail(qs::ErrorCode::kInvalidArgument,
             "codec must be 'auto', 'raw', 'block', 'rice' or 'best' (got '" + a.codec + "')");
    if (a.blockSize != 0 && a.blockSize != 4 && a.blockSize != 8 && a.blockSize != 16)
        fail(qs::ErrorCode::kInvalidArgument, "block_size must be 4, 8 or 16 (got " + std::to_string(a.blockSize) + ")");
    if (a.blockSize && a.codec == "raw")
        fail(qs::ErrorCode::kInvalidArgument, "block_size applies to the block codec, not to codec='raw'");
    if (a.mipFirstLevel > 32) fail(qs::ErrorCode::kInvalidArgument, "mip_first_level must be at most 32");
    o.heightfields.blockSize = a.blockSize;
    o.lossy.maxError = a.maxError;
    o.lossy.minThickness = a.minThickness;
    o.lossy.attrTolerance = a.attrTolerance;
    return o;
}

// Builds from a C-contiguous (d, h, w) array: x fastest, as libqs stores volumes, so the
// array's buffer is the volume (no copy).
Core build(const VolumeIn& a, const BuildArgs& args) {
    const qs::AttrType type = attrTypeOf(a, "the array");
    for (size_t i = 0; i < 3; ++i)
        if (a.shape(i) == 0 || a.shape(i) > UINT32_MAX)
            fail(qs::ErrorCode::kInvalidArgument, "every axis of the array must have 1 to 2^32-1 elements (got shape (" +
                                                      std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) +
                                                      ", " + std::to_string(a.shape(2)) + "))");
    qs::VolumeDesc desc{{uint32_t(a.shape(2)), uint32_t(a.shape(1)), uint32_t(a.shape(0))}, type, args.nodata};
    check(qs::checkDims(desc.dims, type));
    if (args.nodata && *args.nodata > qs::attrMaxValue(type))
        fail(qs::ErrorCode::kInvalidArgument, "nodata " + std::to_string(*args.nodata) + " does not fit " + dtypeName(type));
    const qs::BuildOptions options = buildOptions(args);
    Core c;
    {
        nb::gil_scoped_release release;
        qs::BuildStats st;
        qs::bench::resetPeakRss();
        c.q = unwrap(qs::buildQuadStack(qs::VolumeView(a.data(), desc), options, &st));
        st.peakMemoryBytes = qs::bench::peakRssBytes();
        if (args.mipmaps) {
            qs::MipmapOptions mo;
            mo.firstLevel = args.mipFirstLevel;
            mo.threads = args.threads;
            c.q.setMipmaps(unwrap(qs::buildMipmaps(c.q, mo)));
            st.mipmapBytes = c.q.sections().mipmaps.size();
        }
        c.built = st;
    }
    return c;
}

Core openFile(const std::string& path, bool verify, bool checkInvariant) {
    qs::ReadOptions o;
    o.verifyChecksums = verify;
    o.checkInvariant = checkInvariant;
    Core c;
    nb::gil_scoped_release release;
    c.q = unwrap(qs::readFile(path, o));
    return c;
}

Core fromBytes(nb::bytes data, bool verify, bool checkInvariant) {
    qs::ReadOptions o;
    o.verifyChecksums = verify;
    o.checkInvariant = checkInvariant;
    const auto* p = static_cast<const uint8_t*>(data.data());
    Core c;
    nb::gil_scoped_release release;
    c.q = unwrap(qs::readMemory(std::span<const uint8_t>(p, data.size()), o));  // copies the bytes
    return c;
}

// A file of several variables (format 1.1, VARS): every variable as (name, units,
// scale_factor, add_offset, Core), in the file's order; a file of one gives one entry
// with the name "".
using VariableTuple = std::tuple<std::string, std::string, double, double, Core>;

std::vector<VariableTuple> tuplesOf(qs::Dataset ds) {
    std::vector<VariableTuple> out;
    for (qs::Variable& v : ds.variables) {
        Core c;
        c.q = std::move(v.data);
        out.emplace_back(v.name, v.units, v.scaleFactor, v.addOffset, std::move(c));
    }
    return out;
}

std::vector<VariableTuple> openVariables(const std::string& path, bool verify, bool checkInvariant) {
    qs::ReadOptions o;
    o.verifyChecksums = verify;
    o.checkInvariant = checkInvariant;
    qs::Dataset ds;
    {
        nb::gil_scoped_release release;
        ds = unwrap(qs::readDataset(path, o));
    }
    return tuplesOf(std::move(ds));
}

std::vector<VariableTuple> variablesFromBytes(nb::bytes data, bool verify, bool checkInvariant) {
    qs::ReadOptions o;
    o.verifyChecksums = verify;
    o.checkInvariant = checkInvariant;
    const auto* p = static_cast<const uint8_t*>(data.data());
    qs::Dataset ds;
    {
        nb::gil_scoped_release release;
        ds = unwrap(qs::readDatasetMemory(std::span<const uint8_t>(p, data.size()), o));  // copies the bytes
    }
    return tuplesOf(std::move(ds));
}

// Writes variables on one grid as one file; the georeference and metadata are shared.
// storage= of save and to_bytes: "mapped" or "compact" (qs::WriteOptions::Storage).
qs::WriteOptions writeOptions(const std::string& storage) {
    qs::WriteOptions wo;
    if (storage == "compact")
        wo.storage = qs::WriteOptions::Storage::kCompact;
    else if (storage != "mapped")
        throw nb::value_error(("storage must be 'mapped' or 'compact', not '" + storage + "'").c_str());
    return wo;
}

qs::Dataset datasetOf(const std::vector<VariableTuple>& vars, const std::optional<qs::Georeference>& georef,
                      const std::string& metadata) {
    qs::Dataset ds;
    for (const auto& [name, units, scale, offset, core] : vars)
        ds.variables.push_back(qs::Variable{name, units, scale, offset, core.q});
    ds.georef = georef;
    ds.metadata = metadata;
    return ds;
}

nb::dict statsDict(const qs::BuildStats& st) {
    // Keys as in `qs info --json` ("structure").
    nb::dict codecs, lossy, bytes, matching, seconds, d;
    for (const qs::CodecInfo& c : qs::codecTable()) codecs[c.statsName] = st.codecCount[uint8_t(c.id)];
    for (uint32_t p = qs::detail::kBlockMinLog2; p <= qs::detail::kBlockMaxLog2; ++p)
        codecs[("block_" + std::to_string(1u << p)).c_str()] = st.blockSizeCount[p];
    if (st.codecCount[0]) codecs["unknown"] = st.codecCount[0];
    const qs::LossyReport& l = st.lossy;
    lossy["lossy"] = l.lossy;
    lossy["changed_voxels"] = l.changedVoxels;
    lossy["changed_fraction"] = l.changedFraction;
    lossy["max_voxel_error"] = l.maxVoxelError;
    lossy["mean_voxel_error"] = l.meanVoxelError;
    lossy["unmatched_voxels"] = l.unmatchedVoxels;
    lossy["max_height_error"] = l.maxHeightError;
    lossy["mean_height_error"] = l.meanHeightError;
    lossy["max_value_error"] = l.maxValueError;
    lossy["rmse"] = l.rmse;
    lossy["psnr"] = std::isinf(l.psnr) ? nb::none() : nb::cast(l.psnr);
    lossy["runs_before"] = l.runsBefore;
    lossy["runs_after"] = l.runsAfter;
    lossy["folded_runs"] = l.foldedRuns;
    lossy["values_before"] = l.valuesBefore;
    lossy["values_after"] = l.valuesAfter;
    bytes["tree"] = st.treeBytes;
    bytes["gstacks"] = st.gstackBytes;
    bytes["heightfield_directory"] = st.heightfieldDirBytes;
    bytes["heightfield_data"] = st.heightfieldDataBytes;
    bytes["palette"] = st.paletteBytes;
    bytes["brick_directory"] = st.brickDirBytes;
    bytes["brick_data"] = st.brickDataBytes;
    bytes["total"] = st.totalBytes;
    matching["exact"] = st.mergesExact;
    matching["heuristic"] = st.mergesHeuristic;
    matching["without_match"] = st.mergesWithoutMatch;
    matching["moved_up"] = st.matchedIntervals;
    matching["absorbed"] = st.absorbedGaps;
    seconds["total"] = st.secondsTotal;
    seconds["sbr"] = st.secondsSbr;
    seconds["lossy"] = st.secondsLossy;
    seconds["sequences"] = st.secondsSequences;
    seconds["tree"] = st.secondsTree;
    seconds["encode"] = st.secondsEncode;
    d["columns"] = st.columns;
    d["voxels"] = st.voxels;
    d["sbr_runs"] = st.sbrRuns;
    d["max_runs_per_column"] = st.maxRunsPerColumn;
    d["distinct_sequences"] = st.distinctSequences;
    d["nodes"] = st.nodes;
    d["leaves"] = st.leaves;
    d["empty_nodes"] = st.emptyNodes;
    d["depth"] = st.depth;
    d["intervals"] = st.intervals;
    d["terminal_intervals"] = st.terminalIntervals;
    d["wildcard_intervals"] = st.wildcardIntervals;
    d["heightfields"] = st.heightfields;
    d["inline_tops"] = st.inlineTops;
    d["heightfield_samples"] = st.heightfieldSamples;
    d["raw_heightfield_bytes"] = st.rawHeightfieldBytes;
    d["palette_size"] = st.paletteSize;
    d["bricks"] = st.bricks;
    d["codecs"] = codecs;
    d["mipmap_bytes"] = st.mipmapBytes;
    d["lossy"] = lossy;
    d["bytes"] = bytes;
    d["bpv"] = st.bitsPerVoxel();
    d["matching"] = matching;
    d["seconds"] = seconds;
    d["peak_memory_bytes"] = st.peakMemoryBytes;
    d["threads"] = st.threads;
    return d;
}

nb::dict stats(const Core& c) {
    if (c.built) return statsDict(*c.built);
    qs::BuildStats st = qs::summarize(c.q);
    st.mipmapBytes = c.q.sections().mipmaps.size();
    return statsDict(st);
}
}  // namespace

nb::class_<Core> bindQuadStack(nb::module_& m) {
    return nb::class_<Core>(m, "Core", "A QuadStack held by the compiled module (wrapped by quadstack.QuadStack).")
        .def_static(
            "build",
            [](const VolumeIn& a, const std::string& codec, uint32_t blockSize, uint32_t maxError, uint32_t minThickness,
               uint32_t attrTolerance, bool merge, bool absorb, std::optional<uint32_t> nodata, bool mipmaps,
               uint32_t mipFirstLevel, unsigned threads, bool bricks) {
                BuildArgs b;
                b.bricks = bricks;
                b.codec = codec, b.blockSize = blockSize, b.maxError = maxError, b.minThickness = minThickness;
                b.attrTolerance = attrTolerance, b.merge = merge, b.absorbPinchOuts = absorb, b.nodata = nodata;
                b.mipmaps = mipmaps, b.mipFirstLevel = mipFirstLevel, b.threads = threads;
                return build(a, b);
            },
            "array"_a, "codec"_a = "auto", "block_size"_a = 0, "max_error"_a = 0, "min_thickness"_a = 0,
            "attr_tolerance"_a = 0, "merge"_a = true, "absorb_pinch_outs"_a = true, "nodata"_a = nb::none(),
            "mipmaps"_a = true, "mip_first_level"_a = qs::MipmapOptions{}.firstLevel, "threads"_a = 0, "bricks"_a = true,
            "Builds from a C-contiguous (z, y, x) uint8/uint16/uint32 array, used in place (no copy); the GIL is "
            "released during the build.")
        .def_static("open", &openFile, "path"_a, "verify"_a = true, "check_invariant"_a = false,
                    "Maps a .qs file (queries read the mapping in place; a compact file is decoded at load).")
        .def_static("from_bytes", &fromBytes, "data"_a, "verify"_a = true, "check_invariant"_a = false,
                    "Reads the bytes of a .qs file (copied).")
        .def_static("open_variables", &openVariables, "path"_a, "verify"_a = true, "check_invariant"_a = false,
                    "Maps a .qs file and reads every variable: a list of (name, units, scale_factor, add_offset, "
                    "Core); a file of one variable gives one entry named ''.")
        .def_static("variables_from_bytes", &variablesFromBytes, "data"_a, "verify"_a = true,
                    "check_invariant"_a = false, "open_variables of the bytes of a .qs file (copied).")
        .def_static(
            "save_variables",
            [](const std::string& path, const std::vector<VariableTuple>& vars,
               std::optional<qs::Georeference> georef, const std::string& metadata, const std::string& storage) {
                const qs::Dataset ds = datasetOf(vars, georef, metadata);
                const qs::WriteOptions wo = writeOptions(storage);
                nb::gil_scoped_release release;
                check(qs::writeFile(ds, path, wo));
            },
            "path"_a, "variables"_a, "georef"_a.none(), "metadata"_a, "storage"_a = "mapped",
            "Writes variables on one grid as one .qs file (format 1.1, VARS; one variable: the single-variable "
            "file), atomically.")
        .def_static(
            "variables_to_bytes",
            [](const std::vector<VariableTuple>& vars, std::optional<qs::Georeference> georef,
               const std::string& metadata, const std::string& storage) {
                const std::vector<uint8_t> b =
                    unwrap(qs::serialize(datasetOf(vars, georef, metadata), writeOptions(storage)));
                return nb::bytes(reinterpret_cast<const char*>(b.data()), b.size());
            },
            "variables"_a, "georef"_a.none(), "metadata"_a, "storage"_a = "mapped", "The bytes save_variables writes.")
        .def(
            "save",
            [](const Core& c, const std::string& path, const std::string& storage) {
                const qs::QuadStack snapshot = c.q;  // shares the sections; the GIL is released below
                const qs::WriteOptions wo = writeOptions(storage);
                nb::gil_scoped_release release;
                check(qs::writeFile(snapshot, path, wo));
            },
            "path"_a, "storage"_a = "mapped",
            "Writes a .qs file atomically (temporary file, fsync, rename); storage 'mapped' (queried in place "
            "from a mapping) or 'compact' (codec 6 and LZMA2 sections, decoded at load).")
        .def(
            "to_bytes",
            [](const Core& c, const std::string& storage) {
                const std::vector<uint8_t> b = unwrap(qs::serialize(c.q, writeOptions(storage)));
                return nb::bytes(reinterpret_cast<const char*>(b.data()), b.size());
            },
            "storage"_a = "mapped", "The bytes of the .qs file.")
        .def_prop_ro("dims", [](const Core& c) { return std::array<uint32_t, 3>{c.q.dims().w, c.q.dims().h, c.q.dims().d}; },
                     "(w, h, d) in voxels.")
        .def_prop_ro("dtype", [](const Core& c) { return std::string(dtypeName(c.q.type())); }, "numpy dtype name.")
        .def_prop_ro("nodata", [](const Core& c) { return c.q.nodata(); }, "The nodata value, or None.")
        .def_prop_ro("core_bytes", [](const Core& c) { return c.q.coreBytes(); },
                     "Bytes of the core sections (tree, gstacks, heightfields, palette).")
        .def_prop_ro("mipmap_bytes", [](const Core& c) { return c.q.sections().mipmaps.size(); },
                     "Bytes of the optional min-max mipmaps.")
        .def("stats", &stats, "Build statistics (structure only for a QuadStack read from a file).")
        .def_prop_rw(
            "metadata", [](const Core& c) { return c.q.metadata(); },
            [](Core& c, std::string s) { c.q.setMetadata(std::move(s)); }, "The JSON metadata section (a string).")
        .def_prop_rw(
            "attributes", [](const Core& c) { return c.q.attributes().entries(); },
            [](Core& c, std::vector<qs::AttributeInfo> v) {
                qs::AttributeTable t;
                for (auto& a : v) t.set(std::move(a));
                c.q.setAttributes(std::move(t));
            },
            "The attribute table, sorted by value.")
        .def_prop_rw(
            "georef", [](const Core& c) { return c.q.georef(); },
            [](Core& c, std::optional<qs::Georeference> g) {
                if (g) (void)InverseAffine(*g);  // kInvalidArgument for a singular map
                c.q.setGeoref(std::move(g));
            },
            "The georeference, or None.")
        .def("validate",
             [](const Core& c, bool invariant) {
                 nb::gil_scoped_release release;
                 check(qs::validateStructure(c.q));
                 if (invariant) check(qs::validateInvariant(c.q));
             },
             "invariant"_a = true, "Structural checks, and with invariant=True the layering invariant at every column.");
}

}  // namespace qspy
