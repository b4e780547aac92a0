#include "report.h"

#include <cmath>
#include <cstdio>

#include "cli.h"

namespace qs::cli {

std::string formatBpv(uint64_t bytes, uint64_t voxels) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", voxels ? double(bytes) * 8.0 / double(voxels) : 0.0);
    return buf;
}

namespace {

std::string psnrText(double psnr) {
    if (std::isinf(psnr)) return "inf";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", psnr);
    return buf;
}

}  // namespace

void printBuildStats(std::ostream& os, const BuildStats& st) {
    auto pct = [&](uint64_t b) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%5.1f%%", st.totalBytes ? 100.0 * double(b) / double(st.totalBytes) : 0.0);
        return std::string(buf);
    };
    os << "structure: " << st.nodes << " nodes (" << st.leaves << " leaves, " << st.emptyNodes
       << " without gstack), depth " << st.depth << "\n"
       << "intervals: " << st.intervals << " (" << st.terminalIntervals << " terminal, " << st.wildcardIntervals
       << " wildcard), palette " << st.paletteSize << " values\n"
       << "heightfields: " << st.heightfields << " stored, " << st.inlineTops << " inline tops, "
       << st.heightfieldSamples << " samples (" << humanBytes(st.rawHeightfieldBytes) << " raw)\n";
    if (st.sbrRuns)
        os << "input: " << st.sbrRuns << " SBR runs, " << st.distinctSequences << " distinct column sequences, "
           << "at most " << st.maxRunsPerColumn << " runs per column\n";
    if (st.earlyBricks)
        os << "not layered: one brick leaf, built without the tree (bricks won in every sample window)\n";
    if (st.mergesExact + st.mergesHeuristic + st.mergesWithoutMatch)
        os << "matching: " << st.mergesExact << " exact, " << st.mergesHeuristic << " heuristic, "
           << st.mergesWithoutMatch << " without match; " << st.matchedIntervals << " intervals moved up, "
           << st.absorbedGaps << " pinch-outs absorbed, " << st.collapsedNodes << " nodes collapsed into leaves\n";
    if (st.heightfields) {
        // Codecs from the highest id down (the compressing ones first), each with its count.
        os << "codecs: ";
        const auto table = codecTable();
        for (auto c = table.rbegin(); c != table.rend(); ++c) {
            os << st.codecCount[uint8_t(c->id)] << " " << c->name;
            if (c->id == layout::HfCodec::kBlock)
                os << " (4x4 " << st.blockSizeCount[2] << ", 8x8 " << st.blockSizeCount[3] << ", 16x16 "
                   << st.blockSizeCount[4] << ")";
            os << (c + 1 == table.rend() ? "; " : ", ");
        }
        if (st.codecCount[0]) os << st.codecCount[0] << " of unknown codecs; ";
        os << formatBpv(st.heightfieldDataBytes, st.heightfieldSamples) << " bits per height\n";
    }
    if (st.lossy.lossy || st.lossy.runsBefore) {
        const LossyReport& l = st.lossy;
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "lossy: %llu voxels changed (%.4f%%); voxel error max %u, mean %.4f (%llu unmatched); height "
                      "error max %u, mean %.4f over %llu tops; value error max %u, RMSE %.4f, PSNR %s dB; runs %llu -> "
                      "%llu (%llu folded), values %llu -> %llu\n",
                      (unsigned long long)l.changedVoxels, 100.0 * l.changedFraction, l.maxVoxelError, l.meanVoxelError,
                      (unsigned long long)l.unmatchedVoxels, l.maxHeightError, l.meanHeightError,
                      (unsigned long long)l.quantisedTops, l.maxValueError, l.rmse,
                      psnrText(l.psnr).c_str(), (unsigned long long)l.runsBefore,
                      (unsigned long long)l.runsAfter, (unsigned long long)l.foldedRuns,
                      (unsigned long long)l.valuesBefore, (unsigned long long)l.valuesAfter);
        os << buf;
    }
    os << "bytes: tree " << humanBytes(st.treeBytes) << " " << pct(st.treeBytes) << ", gstacks "
       << humanBytes(st.gstackBytes) << " " << pct(st.gstackBytes) << ", heightfield directory "
       << humanBytes(st.heightfieldDirBytes) << " " << pct(st.heightfieldDirBytes) << ", heightfield data "
       << humanBytes(st.heightfieldDataBytes) << " " << pct(st.heightfieldDataBytes) << ", palette "
       << humanBytes(st.paletteBytes) << " " << pct(st.paletteBytes);
    if (st.bricks)
        os << ", brick directory " << humanBytes(st.brickDirBytes) << " " << pct(st.brickDirBytes) << ", brick data "
           << humanBytes(st.brickDataBytes) << " " << pct(st.brickDataBytes);
    os << "\n"
       << "total: " << humanBytes(st.totalBytes) << " = " << formatBpv(st.totalBytes, st.voxels) << " bpv\n";
    if (st.bricks) {
        os << "bricks: " << st.bricks << " (format 1.1), " << st.brickVoxels << " voxels at "
           << formatBpv(st.brickDataBytes, st.brickVoxels) << " bpv; layouts:";
        static const char* const kLayouts[4] = {"blocks", "packed", "dictionary", "column runs"};
        const char* sep = " ";
        for (int l = 0; l < 4; ++l) {
            if (!st.brickLayoutCount[l]) continue;
            os << sep << st.brickLayoutCount[l] << " " << kLayouts[l];
            sep = ", ";
        }
        os << "\n";
    }
    if (st.mipmapBytes)
        os << "mipmaps: " << humanBytes(st.mipmapBytes) << " = " << formatBpv(st.mipmapBytes, st.voxels)
           << " bpv (optional section)\n";
    if (st.secondsTotal > 0) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "time: %.3f s total (sbr %.3f, lossy %.3f, sequences %.3f, tree %.3f, encode %.3f), %.1f M "
                      "voxels/s on %u threads; peak memory %s\n",
                      st.secondsTotal, st.secondsSbr, st.secondsLossy, st.secondsSequences, st.secondsTree,
                      st.secondsEncode, st.voxels / st.secondsTotal / 1e6, st.threads,
                      humanBytes(st.peakMemoryBytes).c_str());
        os << buf;
    }
}

// {"<statsName>": count, ..., "block_4", "block_8", "block_16"}; "unknown" only when non-zero.
static nlohmann::json codecCountsJson(const BuildStats& st) {
    nlohmann::json j = nlohmann::json::object();
    for (const CodecInfo& c : codecTable()) j[c.statsName] = st.codecCount[uint8_t(c.id)];
    for (uint32_t p = detail::kBlockMinLog2; p <= detail::kBlockMaxLog2; ++p)
        j["block_" + std::to_string(1u << p)] = st.blockSizeCount[p];
    if (st.codecCount[0]) j["unknown"] = st.codecCount[0];
    return j;
}

nlohmann::json buildStatsJson(const BuildStats& st) {
    return {{"nodes", st.nodes},
            {"leaves", st.leaves},
            {"empty_nodes", st.emptyNodes},
            {"depth", st.depth},
            {"intervals", st.intervals},
            {"terminal_intervals", st.terminalIntervals},
            {"wildcard_intervals", st.wildcardIntervals},
            {"heightfields", st.heightfields},
            {"inline_tops", st.inlineTops},
            {"heightfield_samples", st.heightfieldSamples},
            {"raw_heightfield_bytes", st.rawHeightfieldBytes},
            {"palette_size", st.paletteSize},
            {"bricks", st.bricks},
            {"brick_voxels", st.brickVoxels},
            {"brick_layouts",
             {{"blocks", st.brickLayoutCount[0]},
              {"packed", st.brickLayoutCount[1]},
              {"dictionary", st.brickLayoutCount[2]},
              {"column_runs", st.brickLayoutCount[3]}}},
            {"codecs", codecCountsJson(st)},
            {"mipmap_bytes", st.mipmapBytes},
            {"lossy",
             {{"lossy", st.lossy.lossy},
              {"changed_voxels", st.lossy.changedVoxels},
              {"changed_fraction", st.lossy.changedFraction},
              {"max_voxel_error", st.lossy.maxVoxelError},
              {"mean_voxel_error", st.lossy.meanVoxelError},
              {"unmatched_voxels", st.lossy.unmatchedVoxels},
              {"max_height_error", st.lossy.maxHeightError},
              {"mean_height_error", st.lossy.meanHeightError},
              {"max_value_error", st.lossy.maxValueError},
              {"rmse", st.lossy.rmse},
              {"psnr", std::isinf(st.lossy.psnr) ? nlohmann::json(nullptr) : nlohmann::json(st.lossy.psnr)},
              {"runs_before", st.lossy.runsBefore},
              {"runs_after", st.lossy.runsAfter},
              {"folded_runs", st.lossy.foldedRuns},
              {"values_before", st.lossy.valuesBefore},
              {"values_after", st.lossy.valuesAfter}}},
            {"bytes",
             {{"tree", st.treeBytes},
              {"gstacks", st.gstackBytes},
              {"heightfield_directory", st.heightfieldDirBytes},
              {"heightfield_data", st.heightfieldDataBytes},
              {"palette", st.paletteBytes},
              {"brick_directory", st.brickDirBytes},
              {"brick_data", st.brickDataBytes},
              {"total", st.totalBytes}}},
            {"bpv", st.bitsPerVoxel()},
            {"matching",
             {{"exact", st.mergesExact},
              {"heuristic", st.mergesHeuristic},
              {"without_match", st.mergesWithoutMatch},
              {"moved_up", st.matchedIntervals},
              {"absorbed", st.absorbedGaps},
              {"collapsed", st.collapsedNodes}}},
            {"seconds",
             {{"total", st.secondsTotal},
              {"sbr", st.secondsSbr},
              {"lossy", st.secondsLossy},
              {"sequences", st.secondsSequences},
              {"tree", st.secondsTree},
              {"encode", st.secondsEncode}}},
            {"peak_memory_bytes", st.peakMemoryBytes},
            {"threads", st.threads}};
}

void printSizeBreakdown(std::ostream& os, const SizeBreakdown& b, uint64_t fileBytes, uint64_t voxels) {
    const uint64_t total = b.total();
    char buf[256];
    auto row = [&](const char* name, uint64_t bytes, const std::string& detail) {
        std::snprintf(buf, sizeof buf, "  %-22s %12llu  %6.2f%%  %s\n", name, (unsigned long long)bytes,
                      total ? 100.0 * double(bytes) / double(total) : 0.0, detail.c_str());
        os << buf;
    };
    auto pctOf = [](uint64_t part, uint64_t whole) {
        char p[32];
        std::snprintf(p, sizeof p, "%.1f%%", whole ? 100.0 * double(part) / double(whole) : 0.0);
        return std::string(p);
    };
    os << "memory breakdown (paper Table 2), bytes and share of the total:\n";
    row("tree + attributes", b.treeAndAttributes(),
        "tree " + std::to_string(b.tree) + ", gstacks " + std::to_string(b.gstacks) + ", palette " +
            std::to_string(b.palette));
    std::snprintf(buf, sizeof buf, "  %-22s %12llu           %llu samples at %s bits\n", "heightfields raw",
                  (unsigned long long)b.heightfieldsRaw, (unsigned long long)b.samples,
                  b.samples ? std::to_string(b.heightfieldsRaw * 8 / b.samples).c_str() : "0");
    os << buf;
    row("heightfields stored", b.heightfieldsCompressed(),
        formatBpv(b.payloads, b.samples) + " bits/height, " + pctOf(b.heightfieldsCompressed(), b.heightfieldsRaw) +
            " of raw: directory " + std::to_string(b.directory) + ", block headers " + std::to_string(b.blockHeaders) +
            " (" + pctOf(b.blockHeaders, b.payloads) + " of the payloads), anchors " + std::to_string(b.blockAnchors) +
            ", residuals " + std::to_string(b.blockResiduals) + ", raw samples " + std::to_string(b.rawSamples) +
            ", padding " + std::to_string(b.padding));
    if (b.bricks) row("bricks", b.bricks, "brick directory and data (format 1.1)");
    row("mipmaps", b.mipmaps, b.mipmaps ? std::string("optional section") : std::string("absent (built on load)"));
    row("total", total, formatBpv(total, voxels) + " bpv");
    if (fileBytes)
        os << "  file " << fileBytes << " bytes = " << formatBpv(fileBytes, voxels)
           << " bpv (with header, directory, alignment and descriptive sections)\n";
}

nlohmann::json sizeBreakdownJson(const SizeBreakdown& b) {
    return {{"tree_and_attributes", b.treeAndAttributes()},
            {"tree", b.tree},
            {"gstacks", b.gstacks},
            {"palette", b.palette},
            {"heightfield_samples", b.samples},
            {"heightfields_raw", b.heightfieldsRaw},
            {"heightfields_stored", b.heightfieldsCompressed()},
            {"heightfield_directory", b.directory},
            {"block_headers", b.blockHeaders},
            {"block_anchors", b.blockAnchors},
            {"block_residuals", b.blockResiduals},
            {"raw_samples", b.rawSamples},
            {"padding", b.padding},
            {"blocks", b.blocks},
            {"blocks_bilinear", b.blocksBilinear},
            {"blocks_flat", b.blocksFlat},
            {"bricks", b.bricks},
            {"mipmaps", b.mipmaps},
            {"total", b.total()}};
}

}  // namespace qs::cli
