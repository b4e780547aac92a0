// QuadStack benchmark suite — the run: datasets × variants, each step in a child
// process (harness.h), rows collected in the parent.
#include "qs/bench/harness.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <set>
#include <thread>

#include "child.h"
#include "qs/gen/generate.h"

namespace qs::bench {

using detail::Clock;
using detail::secondsSince;

std::vector<Variant> standardVariants() {
    std::vector<Variant> v;
    auto add = [&](std::string name, std::string rep, std::string description) {
        Variant x;
        x.name = std::move(name);
        x.representation = std::move(rep);
        x.description = std::move(description);
        v.push_back(std::move(x));
        return &v.back();
    };
    add("dense", "dense", "the voxel grid in its native type");
    add("sbr", "sbr", "per-column runs with a column offset table (paper §4)");
    add("octree", "octree", "pointerless octree, homogeneous nodes collapsed");
    add("gigavoxels", "gigavoxels", "GigaVoxels-style octree: node tiles of 2x2x2 nodes, a pool of 8^3 bricks");
    add("block444", "block444", "4x4x4 blocks after Guthe & Goesele 2016");
    add("openvdb", "openvdb", "OpenVDB Int32Grid, pruned; .vdb file with its own compression");
    // NetCDF-4 point queries decompress a chunk whenever the cache misses (about a
    // millisecond each): fewer queries are timed.
    Variant* nc = add("netcdf4", "netcdf4",
                      "NetCDF-4 (netcdf-c): chunks of whole columns x 64 x 64, deflate 9 + shuffle, netcdf-c's default chunk cache");
    nc->maxQueries = 5000;
    nc = add("netcdf4-64", "netcdf4", "NetCDF-4 (netcdf-c): 64^3 chunks, deflate 9 + shuffle, netcdf-c's default chunk cache");
    nc->options.netcdf.chunkZ = 64;
    nc->maxQueries = 5000;
    nc = add("netcdf4-64-nocache", "netcdf4",
             "NetCDF-4 64^3 chunks without a chunk cache: every query decompresses its chunks");
    nc->options.netcdf.chunkZ = 64;
    nc->options.netcdf.chunkCacheBytes = 0;
    nc->maxQueries = 1000;
    add("zstd", "zstd", "zstd -19 of the dense grid (no random access)");
    add("xz", "xz", "xz -9 of the dense grid (no random access)");
    add("quadstack-raw", "quadstack", "QuadStack, heightfields raw (16/32 bit)")->options.quadstack.heightfields.codec =
        CodecChoice::kRaw;
    add("quadstack", "quadstack", "QuadStack, block codec or raw per heightfield, whichever is smaller (default)")
        ->options.quadstack.heightfields.codec = CodecChoice::kAuto;
    for (uint32_t e : {1u, 2u}) {
        Variant* x = add("quadstack-e" + std::to_string(e), "quadstack",
                         "QuadStack, lossy heights |h' - h| <= " + std::to_string(e) + " voxel" + (e > 1 ? "s" : ""));
        x->lossy = true;
        x->maxError = e;
        x->options.quadstack.lossy.maxError = e;
    }
    // A representation this build lacks (openvdb without QS_WITH_VDB) is no variant.
    const auto known = convert::representationNames();
    std::erase_if(v, [&](const Variant& x) {
        return std::find(known.begin(), known.end(), x.representation) == known.end();
    });
    return v;
}

const Row* Results::find(const std::string& dataset, const std::string& representation,
                         const std::string& metric) const {
    for (const Row& r : rows)
        if (r.metric == metric && r.dataset == dataset && r.representation == representation) return &r;
    return nullptr;
}

namespace {

std::string dimsText(const Dims& d) {
    return std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d);
}

struct Progress {
    const BenchOptions& options;
    Clock::time_point start;
    void operator()(const std::string& what) const {
        if (!options.progress) return;
        char head[32];
        std::snprintf(head, sizeof head, "[%7.1f s] ", secondsSince(start));
        options.progress(head + what);
    }
};

Row sampleRow(const std::string& ds, const std::string& rep, const std::string& metric, const std::string& unit,
              const std::vector<double>& samples) {
    Row r;
    r.dataset = ds;
    r.representation = rep;
    r.metric = metric;
    r.unit = unit;
    r.value = detail::median(samples);
    r.samples = uint32_t(samples.size());
    r.min = *std::min_element(samples.begin(), samples.end());
    r.max = *std::max_element(samples.begin(), samples.end());
    return r;
}

// The timed builds of one variant, each in its own child.
void timedBuilds(const Variant& v, const DatasetInfo& ds, const VolumeView& input, const BenchOptions& o,
                 Results& res) {
    std::vector<double> seconds, peaks, own;
    bool allReset = true;
    const bool archival = v.representation == "zstd" || v.representation == "xz";
    const uint32_t reps = archival && o.archivalReps ? o.archivalReps : o.reps;
    for (uint32_t i = 0; i < reps; ++i) {
        const detail::ChildResult c =
            detail::runInChild([&](std::string& out) { return detail::measureBuild(v, input, out); });
        std::vector<Row> rows;
        std::vector<std::string> errors;
        detail::parseRows(c.output, ds.name, v.name, rows, errors);
        if (!c.exitedOk || !errors.empty()) {
            res.failures.push_back(ds.name + "/" + v.name + ": build: " +
                                   (errors.empty() ? c.failure : errors.front()));
            return;
        }
        double resident = 0;
        for (const Row& r : rows) {
            if (r.metric == "build_s") seconds.push_back(r.value);
            if (r.metric == "resident_before_build") resident = r.value;
            if (r.metric == "hwm_reset" && r.value == 0) allReset = false;
        }
        const double extra = std::max(0.0, double(c.maxRssBytes) - resident);
        own.push_back(extra);
        peaks.push_back(double(input.byteSize()) + extra);
    }
    res.rows.push_back(sampleRow(ds.name, v.name, "build_s", "s", seconds));
    Row mv = sampleRow(ds.name, v.name, "build_mvoxel_s", "Mvoxel/s", seconds);
    mv.value = double(ds.voxels) / mv.value / 1e6;
    const double slow = *mv.max, fast = *mv.min;
    mv.min = double(ds.voxels) / slow / 1e6;
    mv.max = double(ds.voxels) / fast / 1e6;
    res.rows.push_back(mv);
    res.rows.push_back(sampleRow(ds.name, v.name, "build_peak_bytes", "bytes", peaks));
    res.rows.push_back(sampleRow(ds.name, v.name, "build_own_bytes", "bytes", own));
    Row flag;
    flag.dataset = ds.name, flag.representation = v.name, flag.metric = "build_hwm_reset", flag.unit = "flag";
    flag.value = allReset ? 1 : 0;
    res.rows.push_back(flag);
}

// One child: sizes only, or everything but the timed builds.
void measureChild(const Variant& v, const DatasetInfo& ds, const VolumeView& input, const Sbr& sbr,
                  const detail::QuerySet& q, const BenchOptions& o, const Progress& say, Results& res) {
    BenchOptions co = o;
    co.progress = [&say](const std::string& line) { say(line); };
    const detail::ChildResult c = detail::runInChild([&](std::string& out) {
        return o.sizesOnly ? detail::measureSizes(v, input, sbr, out)
                           : detail::measureQueries(v, input, sbr, q, co, out);
    });
    std::vector<std::string> errors;
    detail::parseRows(c.output, ds.name, v.name, res.rows, errors);
    if (!errors.empty())
        for (const std::string& e : errors) res.failures.push_back(ds.name + "/" + v.name + ": " + e);
    else if (!c.exitedOk)
        res.failures.push_back(ds.name + "/" + v.name + ": " + c.failure);
}

std::string summary(const Results& res, const std::string& ds, const Variant& v, bool sizesOnly) {
    std::string s;
    char buf[96];
    auto add = [&](const char* metric, const char* fmt) {
        if (const Row* r = res.find(ds, v.name, metric)) {
            std::snprintf(buf, sizeof buf, fmt, r->value);
            s += buf;
        }
    };
    add("file_bpv", "file %.4f bpv");
    add("memory_bpv", ", memory %.4f bpv");
    if (!sizesOnly) {
        add("build_s", ", build %.3f s");
        add("point_random_ns", ", random %.0f ns");
    }
    add("max_voxel_error", ", max error %.0f");
    return s.empty() ? "failed" : s;
}

void addDatasetRow(Results& res, const std::string& ds, const std::string& metric, double value,
                   const std::string& unit) {
    Row r;
    r.dataset = ds;
    r.metric = metric;
    r.value = value;
    r.unit = unit;
    res.rows.push_back(r);
}

}  // namespace

Expected<Results> run(const BenchOptions& options) {
    Results res;
    res.options = options;
    if (options.reps == 0) return Status(ErrorCode::kInvalidArgument, "reps must be at least 1");
    if (!(options.scale > 0)) return Status(ErrorCode::kInvalidArgument, "scale must be positive");
    const std::vector<std::string> allFamilies = gen::familyNames();
    std::vector<std::string> families = options.families.empty() ? allFamilies : options.families;
    for (const std::string& f : families)
        if (std::find(allFamilies.begin(), allFamilies.end(), f) == allFamilies.end()) {
            std::string known;
            for (const std::string& n : allFamilies) known += (known.empty() ? "" : ", ") + n;
            return Status(ErrorCode::kNotFound, "unknown dataset family '" + f + "' (known: " + known + ")");
        }
    const std::vector<Variant> all = standardVariants();
    if (options.variants.empty()) {
        res.variants = all;
    } else {
        for (const std::string& name : options.variants) {
            auto it = std::find_if(all.begin(), all.end(), [&](const Variant& v) { return v.name == name; });
            if (it == all.end()) {
                std::string known;
                for (const Variant& v : all) known += (known.empty() ? "" : ", ") + v.name;
                return Status(ErrorCode::kNotFound, "unknown representation '" + name + "' (known: " + known + ")");
            }
            res.variants.push_back(*it);
        }
    }
    for (Variant& v : res.variants) v.options.threads = options.threads;
    res.machine = machineInfo();

    const auto start = Clock::now();
    const Progress say{options, start};
    // The load guard (sizes-only runs time nothing and are never loaded).
    res.load.limit = options.maxLoadPerCore * std::max(1u, res.machine.cores);
    CpuTimes lastCpu;
    auto sampleLoad = [&](const std::string& step) -> Status {
        if (options.sizesOnly) return Status::ok();
        CpuTimes now = cpuTimes();
        if (res.load.samples == 0) {
            // The start: other work over a short window (the 1-minute average would still
            // hold a build that has just finished, and not yet one that has just started).
            lastCpu = now;
            std::this_thread::sleep_for(std::chrono::seconds(2));
            now = cpuTimes();
        } else if (now.wall - lastCpu.wall < 1.0) {
            return Status::ok();  // too short to tell 10-ms ticks from work: measured at the next step
        }
        const double l = otherCores(lastCpu, now);
        lastCpu = now;
        if (l < 0) return Status::ok();
        const double average = loadAverage1();
        if (res.load.samples++ == 0) res.load.atStart = l, res.load.averageAtStart = average;
        res.load.max = std::max(res.load.max, l);
        res.load.averageMax = std::max(res.load.averageMax, average);
        if (l > res.load.limit && !res.load.loaded) {
            res.load.loaded = true;
            res.load.firstExceeded = step;
            char buf[200];
            std::snprintf(buf, sizeof buf, "other processes used %.2f cores, above %.2f (%.2f per core on %u cores), %s",
                          l, res.load.limit, options.maxLoadPerCore, res.machine.cores,
                          res.load.samples == 1 ? "at the start" : ("before " + step).c_str());
            if (options.refuseLoaded)
                return Status(ErrorCode::kUnsupported,
                              std::string(buf) + ": --refuse-loaded does not time on a loaded machine (without it "
                                                 "the run goes on and marks every timing loaded)");
            say(std::string("LOADED: ") + buf + "; every timing of this run is marked loaded");
        }
        return Status::ok();
    };
    QS_RETURN_IF_ERROR(sampleLoad("the start"));
    for (const std::string& family : families) {
        const auto t0 = Clock::now();
        gen::GenParams p;
        p.family = family;
        p.scale = options.scale;
        p.seed = options.seed;
        p.threads = options.threads;
        QS_ASSIGN_OR_RETURN(Dims dims, gen::resolveDims(p));
        say(family + " " + dimsText(dims) + ": generating");
        QS_ASSIGN_OR_RETURN(Volume volume, gen::generate(p));
        SbrOptions so;
        so.threads = options.threads;
        QS_ASSIGN_OR_RETURN(Sbr sbr, buildSbr(volume.view(), so));
        const gen::VolumeStats st = gen::computeStats(sbr, volume.desc().nodata);
        DatasetInfo ds;
        ds.name = family;
        ds.dims = dims;
        ds.voxels = dims.voxels();
        ds.maxRuns = st.maxRunsPerColumn;
        ds.meanRuns = st.meanRunsPerColumn;
        ds.distinctSequences = st.distinctSequences;
        addDatasetRow(res, family, "voxels", double(ds.voxels), "voxels");
        addDatasetRow(res, family, "max_runs_per_column", st.maxRunsPerColumn, "runs");
        addDatasetRow(res, family, "mean_runs_per_column", st.meanRunsPerColumn, "runs");
        addDatasetRow(res, family, "distinct_sequences", double(st.distinctSequences), "count");
        addDatasetRow(res, family, "layers", double(st.layers), "count");
        detail::QuerySet q = options.sizesOnly ? detail::QuerySet{}
                                               : detail::makeQueries(dims, options.pointQueries,
                                                                     options.columnQueries, options.seed);
        QS_ASSIGN_OR_RETURN(gen::FamilyInfo info, gen::familyInfo(family));
        q.tf = TransferFunction::fromAttributes(info.attributes, volume.desc().nodata);
        q.dataset = family;
        for (const Variant& v : res.variants) {
            const size_t failuresBefore = res.failures.size();
            QS_RETURN_IF_ERROR(sampleLoad(family + "/" + v.name));
            say(family + " " + dimsText(dims) + " " + v.name + (options.sizesOnly ? ": sizes" : ": builds"));
            if (!options.sizesOnly) {
                timedBuilds(v, ds, volume.view(), options, res);
                say(family + " " + dimsText(dims) + " " + v.name + ": queries");
            }
            if (res.failures.size() == failuresBefore) measureChild(v, ds, volume.view(), sbr, q, options, say, res);
            say(family + " " + dimsText(dims) + " " + v.name + ": " +
                (res.failures.size() == failuresBefore ? summary(res, family, v, options.sizesOnly)
                                                       : "FAILED: " + res.failures.back()));
        }
        if (!options.zarrPython.empty()) {
            QS_RETURN_IF_ERROR(sampleLoad(family + "/zarr"));
            say(family + " " + dimsText(dims) + " zarr: Zarr v3 through Python");
            std::string info;
            if (Status s = detail::measureZarr(options, family, volume.view(), q, res.rows, info); !s) {
                res.failures.push_back(family + "/zarr: " + s.message());
                say(family + " " + dimsText(dims) + " zarr: FAILED: " + s.message());
            } else {
                res.zarrInfo = info;
                const Row* b = res.find(family, "zarr", "file_bpv");
                say(family + " " + dimsText(dims) + " zarr: " + (b ? std::to_string(b->value) : "?") + " bpv (" + info +
                    ")");
            }
        }
        if (!options.sizesOnly && options.renderWidth && options.renderHeight && !options.vtkPython.empty()) {
            QS_RETURN_IF_ERROR(sampleLoad(family + "/vtk"));
            say(family + " " + dimsText(dims) + " vtk: rendering (VTK's GPU ray caster on the dense grid)");
            std::string info;
            if (Status s = detail::renderVtk(options, family, volume.view(), q.tf, res.rows, info); !s) {
                res.failures.push_back(family + "/vtk: " + s.message());
                say(family + " " + dimsText(dims) + " vtk: FAILED: " + s.message());
            } else {
                res.vtkInfo = info;
                const Row* m = res.find(family, "vtk", "render_composite_ms");
                say(family + " " + dimsText(dims) + " vtk: composite " + (m ? std::to_string(m->value) : "?") +
                    " ms/frame (" + info + ")");
            }
        }
        ds.seconds = secondsSince(t0);
        res.datasets.push_back(ds);
    }
    QS_RETURN_IF_ERROR(sampleLoad("the end"));
    if (!res.zarrInfo.empty()) {
        Variant v;
        v.name = v.representation = "zarr";
        v.description = "Zarr v3 of the dense grid: " + res.zarrInfo + "; every query decompresses its chunk";
        res.variants.push_back(v);
    }
    if (!res.vtkInfo.empty()) {
        Variant v;
        v.name = v.representation = "vtk";
        v.description = "VTK's GPU volume ray caster (vtkGPUVolumeRayCastMapper) on the dense grid: " + res.vtkInfo;
        res.variants.push_back(v);
    }
    // Every timing carries min / median / max: a single sample is its own spread.
    for (Row& row : res.rows)
        if (isTimingUnit(row.unit) && !row.min) row.min = row.max = row.value;
    res.seconds = secondsSince(start);
    return res;
}

}  // namespace qs::bench
