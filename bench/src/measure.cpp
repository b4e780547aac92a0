// QuadStack benchmark suite — what a child measures for one variant on one dataset.
// Every representation is driven through qs/convert/representation.h only, so each is
// measured by the same code; QuadStack variants add libqs's own statistics.
#include <algorithm>
#include <cstring>
#include <functional>

#include "child.h"
#include "qs/inspect.h"
#include "qs/io.h"
#include "qs/lossy.h"
#include "qs/mipmap.h"
#include "qs/quadstack.h"
#include "qs/convert/render_io.h"
#include <filesystem>

namespace qs::bench::detail {

namespace {

constexpr uint64_t kPointBatch = 1000;   // point queries per timed batch
constexpr uint64_t kColumnBatch = 64;    // columns per timed batch

double bpv(uint64_t bytes, uint64_t voxels) { return voxels ? double(bytes) * 8.0 / double(voxels) : 0.0; }

Expected<std::unique_ptr<convert::Representation>> buildVariant(const Variant& v, const VolumeView& input,
                                                                  unsigned threads) {
    convert::RepresentationOptions o = v.options;
    o.threads = threads;
    QS_ASSIGN_OR_RETURN(std::unique_ptr<convert::Representation> rep, convert::makeRepresentation(v.representation, o));
    QS_RETURN_IF_ERROR(rep->build(input));
    return rep;
}

// Sizes of a built representation; returns its file bytes.
Expected<std::vector<uint8_t>> appendSizes(const convert::Representation& rep, const VolumeView& input,
                                           std::string& out) {
    const uint64_t voxels = input.dims().voxels();
    const uint64_t dense = input.byteSize();
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> file, rep.serialize());
    const uint64_t mem = rep.memoryBytes();
    appendRow(out, "memory_bytes", double(mem), "bytes");
    appendRow(out, "memory_bpv", bpv(mem, voxels), "bpv");
    appendRow(out, "memory_pct_dense", 100.0 * double(mem) / double(dense), "%");
    appendRow(out, "file_bytes", double(file.size()), "bytes");
    appendRow(out, "file_bpv", bpv(file.size(), voxels), "bpv");
    appendRow(out, "file_pct_dense", 100.0 * double(file.size()) / double(dense), "%");
    return file;
}

// Lossless: the decode must be the input. Lossy: the voxel error against the input,
// which must stay within the variant's bound.
Status appendDecodeCheck(const Variant& v, const VolumeView& input, const Sbr& inputSbr, const Volume& decoded,
                         std::string& out) {
    if (!v.lossy) {
        if (auto diff = firstDifference(input, decoded.view()))
            return {ErrorCode::kCorrupt, v.name + ": decode differs from the input at voxel " + std::to_string(*diff)};
        appendRow(out, "lossless_verified", 1, "flag");
        return Status::ok();
    }
    QS_ASSIGN_OR_RETURN(Sbr decodedSbr, buildSbr(decoded.view()));
    QS_ASSIGN_OR_RETURN(LossyReport rep, compareSbr(inputSbr, decodedSbr));
    appendRow(out, "changed_voxels", double(rep.changedVoxels), "voxels");
    appendRow(out, "changed_pct", 100.0 * rep.changedFraction, "%");
    appendRow(out, "max_voxel_error", rep.maxVoxelError, "voxels");
    appendRow(out, "mean_voxel_error", rep.meanVoxelError, "voxels");
    if (rep.maxVoxelError > v.maxError)
        return {ErrorCode::kCorrupt, v.name + ": voxel error " + std::to_string(rep.maxVoxelError) +
                                         " exceeds the bound " + std::to_string(v.maxError)};
    return Status::ok();
}

void appendTiming(std::string& out, const std::string& metric, const BatchTiming& t) {
    appendRow(out, metric, t.median, "ns", t.batches, t.min, t.max);
}

Status pointQueries(const Variant& v, const convert::Representation& rep, const VolumeView& truth,
                    const std::vector<uint32_t>& xs, const std::vector<uint32_t>& ys, const std::vector<uint32_t>& zs,
                    const std::string& metric, std::string& out) {
    uint64_t sum = 0, expected = 0;
    const uint64_t n = v.maxQueries ? std::min<uint64_t>(v.maxQueries, xs.size()) : xs.size();
    for (size_t i = 0; i < n; ++i) expected += truth.at(xs[i], ys[i], zs[i]);
    const BatchTiming t = timeBatches(n, v.maxQueries ? kPointBatch / 10 : kPointBatch, [&](uint64_t b, uint64_t e) {
        uint64_t s = 0;
        for (uint64_t i = b; i < e; ++i) s += rep.sampleUnchecked(xs[i], ys[i], zs[i]);
        sum += s;
    });
    if (sum != expected) return {ErrorCode::kCorrupt, v.name + ": " + metric + " answers disagree with the decode"};
    appendTiming(out, metric, t);
    return Status::ok();
}

// Times query(x, y, sum) over the shared columns (it adds the values of the column's d
// voxels to sum), checks the sums against the decode and appends the time per column
// (us) and the throughput (M voxels/s) as <prefix>_us and <prefix>_mvoxel_s.
Status timeColumns(const Variant& v, const VolumeView& truth, const QuerySet& q, const std::string& prefix,
                   const std::function<Status(uint32_t x, uint32_t y, uint64_t& sum)>& query, std::string& out) {
    const uint32_t d = truth.dims().d;
    uint64_t sum = 0, expected = 0;
    const uint64_t n = v.maxQueries ? std::min<uint64_t>(v.maxQueries / 8, q.colX.size()) : q.colX.size();
    for (size_t i = 0; i < n; ++i)
        for (uint32_t z = 0; z < d; ++z) expected += truth.at(q.colX[i], q.colY[i], z);
    Status failed;
    const BatchTiming t = timeBatches(n, v.maxQueries ? kColumnBatch / 8 : kColumnBatch, [&](uint64_t b, uint64_t e) {
        for (uint64_t i = b; i < e; ++i)
            if (Status s = query(q.colX[i], q.colY[i], sum); !s) failed = s;
    });
    QS_RETURN_IF_ERROR(failed);
    if (sum != expected) return {ErrorCode::kCorrupt, v.name + ": " + prefix + " answers disagree with the decode"};
    appendRow(out, prefix + "_us", t.median / 1e3, "us", t.batches, t.min / 1e3, t.max / 1e3);
    appendRow(out, prefix + "_mvoxel_s", double(d) / t.median * 1e3, "Mvoxel/s", t.batches, double(d) / t.max * 1e3,
              double(d) / t.min * 1e3);
    return Status::ok();
}

// Column queries through the common interface: a 1 × 1 × d box decode per column.
Status columnDecodes(const Variant& v, const convert::Representation& rep, const VolumeView& truth,
                     const QuerySet& q, std::string& out) {
    const uint32_t d = truth.dims().d;
    std::vector<uint8_t> buf(size_t(d) * attrBytes(truth.type()));
    const VolumeView col(buf.data(), VolumeDesc{Dims{1, 1, d}, truth.type(), {}});
    return timeColumns(v, truth, q, "column_decode", [&](uint32_t x, uint32_t y, uint64_t& sum) {
        QS_RETURN_IF_ERROR(rep.decodeBoxInto(Box{x, y, 0, x + 1, y + 1, d}, buf.data(), buf.size()));
        for (uint32_t z = 0; z < d; ++z) sum += col.at(z);
        return Status::ok();
    }, out);
}

// The paper's Table 2 breakdown of qs, with the mipmaps built (deterministic: sizes only).
Status appendBreakdown(QuadStack& qs, uint64_t voxels, std::string& out) {
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> mips, buildMipmaps(qs));
    qs.setMipmaps(std::move(mips));
    QS_ASSIGN_OR_RETURN(SizeBreakdown b, sizeBreakdown(qs));
    appendRow(out, "qs_tree_attr_bytes", double(b.treeAndAttributes()), "bytes");
    appendRow(out, "qs_hf_raw_bytes", double(b.heightfieldsRaw), "bytes");
    appendRow(out, "qs_hf_stored_bytes", double(b.heightfieldsCompressed()), "bytes");
    appendRow(out, "qs_block_header_bytes", double(b.blockHeaders), "bytes");
    appendRow(out, "qs_brick_bytes", double(b.bricks), "bytes");
    appendRow(out, "qs_mipmap_bytes", double(b.mipmaps), "bytes");
    appendRow(out, "qs_total_with_mipmaps_bpv", bpv(b.total(), voxels), "bpv");
    // The same parts in the compact file (`qs convert`'s default, with these mipmaps): the
    // bytes each part's sections take in it (codec 6, LZMA2).
    WriteOptions wo;
    wo.storage = WriteOptions::Storage::kCompact;
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> file, serialize(qs, wo));
    FileInfo fi;
    QS_RETURN_IF_ERROR(readMemory(file, {}, &fi).status());
    uint64_t tree = 0, hf = 0, bricks = 0, mipmaps = 0;
    for (const SectionInfo& s : fi.sections) {
        if (s.id == kSectionTree || s.id == kSectionGstacks || s.id == kSectionPalette || s.id == kSectionAttributes)
            tree += s.size;
        else if (s.id == kSectionHfDirectory || s.id == kSectionHfData)
            hf += s.size;
        else if (s.id == kSectionBrickDirectory || s.id == kSectionBrickData)
            bricks += s.size;
        else if (s.id == kSectionMipmaps)
            mipmaps += s.size;
    }
    appendRow(out, "qs_file_tree_attr_bytes", double(tree), "bytes");
    appendRow(out, "qs_file_hf_bytes", double(hf), "bytes");
    appendRow(out, "qs_file_brick_bytes", double(bricks), "bytes");
    appendRow(out, "qs_file_mipmap_bytes", double(mipmaps), "bytes");
    appendRow(out, "qs_file_with_mipmaps_bytes", double(file.size()), "bytes");
    return Status::ok();
}

// QuadStack's own column query (runs, the "virtual borehole"), its build statistics
// (phase times, merge paths) and the paper's Table 2 breakdown with mipmaps.
Status quadstackExtras(const Variant& v, const VolumeView& input, const VolumeView& truth, const QuerySet& q,
                       unsigned threads, std::string& out) {
    BuildOptions o = v.options.quadstack;
    o.threads = threads;
    BuildStats st;
    QS_ASSIGN_OR_RETURN(QuadStack qs, buildQuadStack(input, o, &st));
    appendRow(out, "qs_nodes", double(st.nodes), "count");
    appendRow(out, "qs_intervals", double(st.intervals), "count");
    appendRow(out, "qs_heightfields", double(st.heightfields), "count");
    appendRow(out, "qs_merges_exact", double(st.mergesExact), "count");
    appendRow(out, "qs_merges_heuristic", double(st.mergesHeuristic), "count");
    appendRow(out, "qs_sbr_s", st.secondsSbr, "s");
    appendRow(out, "qs_tree_s", st.secondsSequences + st.secondsTree, "s");
    appendRow(out, "qs_encode_s", st.secondsEncode, "s");
    if (st.lossy.lossy) appendRow(out, "max_height_error", st.lossy.maxHeightError, "voxels");

    QS_RETURN_IF_ERROR(appendBreakdown(qs, input.dims().voxels(), out));

    std::vector<ColumnRun> runs;
    return timeColumns(v, truth, q, "column_runs", [&](uint32_t x, uint32_t y, uint64_t& sum) {
        QS_RETURN_IF_ERROR(qs.column(x, y, runs));
        for (const ColumnRun& r : runs) sum += uint64_t(r.value) * (r.top - r.bottom);
        return Status::ok();
    }, out);
}

// The five standard views in both modes on the loaded representation (options.threads):
// render_<mode>_ms (median over the views, fastest and slowest) and render_<mode>_mrays_s.
Status renderViews(const Variant& v, const convert::Representation& rep, const QuerySet& q,
                   const BenchOptions& options, std::string& out) {
    std::string images;
    if (!options.imageDir.empty()) {
        images = options.imageDir + "/" + q.dataset;
        std::error_code ec;
        std::filesystem::create_directories(images, ec);
        if (ec) return {ErrorCode::kIoError, "cannot create the image folder '" + images + "': " + ec.message()};
    }
    // One untimed frame first: a ray caster may set up on its first frame (QuadStack builds
    // mipmaps when the file has none).
    RenderSettings warm;
    warm.width = warm.height = 1;
    warm.tf = q.tf;
    QS_ASSIGN_OR_RETURN(warm.camera, standardView(rep.dims(), 0));
    QS_RETURN_IF_ERROR(rep.render(warm).status());
    for (RenderMode mode : {RenderMode::kSurface, RenderMode::kComposite}) {
        RenderSettings s;
        s.width = options.renderWidth, s.height = options.renderHeight;
        s.mode = mode;
        s.tf = q.tf;
        s.threads = options.threads;
        std::vector<double> ms;
        for (uint32_t view = 0; view < kStandardViewCount; ++view) {
            QS_ASSIGN_OR_RETURN(s.camera, standardView(rep.dims(), view));
            QS_ASSIGN_OR_RETURN(convert::Representation::RenderResult r, rep.render(s));
            ms.push_back(1e3 * r.seconds);
            if (!images.empty())
                QS_RETURN_IF_ERROR(convert::writePng(images + "/" + v.name + "_" + renderModeName(mode) + "_view" +
                                                         std::to_string(view) + ".png",
                                                     r.image));
        }
        const auto [lo, hi] = std::minmax_element(ms.begin(), ms.end());
        const double rays = double(s.width) * s.height / 1e6, med = median(ms);
        const std::string m = std::string("render_") + renderModeName(mode);
        appendRow(out, m + "_ms", med, "ms", uint32_t(ms.size()), *lo, *hi);
        appendRow(out, m + "_mrays_s", rays / (med / 1e3), "Mrays/s", uint32_t(ms.size()), rays / (*hi / 1e3),
                  rays / (*lo / 1e3));
    }
    return Status::ok();
}

}  // namespace

Status measureBuild(const Variant& v, const VolumeView& input, std::string& out) {
    bool reset = false;
    const uint64_t resident = startMemoryAccounting(reset);
    QS_ASSIGN_OR_RETURN(auto rep, buildVariant(v, input, v.options.threads));
    appendRow(out, "build_s", rep->buildSeconds(), "s");
    appendRow(out, "resident_before_build", double(resident), "bytes");
    appendRow(out, "hwm_reset", reset ? 1 : 0, "flag");
    return Status::ok();
}

Status measureSizes(const Variant& v, const VolumeView& input, const Sbr& inputSbr, std::string& out) {
    QS_ASSIGN_OR_RETURN(auto rep, buildVariant(v, input, v.options.threads));
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> file, appendSizes(*rep, input, out));
    if (v.lossy) {
        QS_ASSIGN_OR_RETURN(Volume decoded, rep->decode());
        QS_RETURN_IF_ERROR(appendDecodeCheck(v, input, inputSbr, decoded, out));
    }
    if (v.representation == "quadstack") {  // the breakdown of the file just written
        rep.reset();
        QS_ASSIGN_OR_RETURN(QuadStack qs, readMemory(file));
        QS_RETURN_IF_ERROR(appendBreakdown(qs, input.dims().voxels(), out));
    }
    return Status::ok();
}

Status measureQueries(const Variant& v, const VolumeView& input, const Sbr& inputSbr, const QuerySet& q,
                      const BenchOptions& options, std::string& out) {
    const uint64_t voxels = input.dims().voxels();
    auto say = [&](const std::string& what) {
        if (options.progress) options.progress("    " + v.name + ": " + what);
    };
    QS_ASSIGN_OR_RETURN(auto rep, buildVariant(v, input, v.options.threads));
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> file, appendSizes(*rep, input, out));

    // Full decode (all build threads) and its check.
    say("decode");
    std::vector<double> decodes;
    Volume decoded;
    for (uint32_t i = 0; i < std::max(1u, options.decodeReps); ++i) {
        decoded = Volume();
        const auto t0 = Clock::now();
        QS_ASSIGN_OR_RETURN(decoded, rep->decode());
        decodes.push_back(secondsSince(t0));
    }
    const auto [dmin, dmax] = std::minmax_element(decodes.begin(), decodes.end());
    const double dmed = median(decodes);
    appendRow(out, "decode_s", dmed, "s", uint32_t(decodes.size()), *dmin, *dmax);
    appendRow(out, "decode_mvoxel_s", double(voxels) / dmed / 1e6, "Mvoxel/s", uint32_t(decodes.size()),
              double(voxels) / *dmax / 1e6, double(voxels) / *dmin / 1e6);
    QS_RETURN_IF_ERROR(appendDecodeCheck(v, input, inputSbr, decoded, out));
    rep.reset();

    // Queries run single-threaded on the representation loaded back from its file (the
    // load is timed and validates the file; box decodes would otherwise fork workers).
    say("load");
    convert::RepresentationOptions single = v.options;
    single.threads = 1;
    QS_ASSIGN_OR_RETURN(auto loaded, convert::makeRepresentation(v.representation, single));
    const auto t0 = Clock::now();
    QS_RETURN_IF_ERROR(loaded->load(file));
    appendRow(out, "load_s", secondsSince(t0), "s");
    file = {};

    if (loaded->supportsRandomAccess()) {
        say("point queries");
        QS_RETURN_IF_ERROR(pointQueries(v, *loaded, decoded.view(), q.rx, q.ry, q.rz, "point_random_ns", out));
        QS_RETURN_IF_ERROR(pointQueries(v, *loaded, decoded.view(), q.cx, q.cy, q.cz, "point_coherent_ns", out));
        say("column queries");
        QS_RETURN_IF_ERROR(columnDecodes(v, *loaded, decoded.view(), q, out));
    }
    if (options.renderWidth && options.renderHeight && loaded->supportsRendering()) {
        say("rendering");
        QS_RETURN_IF_ERROR(renderViews(v, *loaded, q, options, out));
    }
    if (v.representation == "quadstack") {
        say("build statistics, mipmaps, column runs");
        QS_RETURN_IF_ERROR(quadstackExtras(v, input, decoded.view(), q, v.options.threads, out));
    }
    return Status::ok();
}

}  // namespace qs::bench::detail
