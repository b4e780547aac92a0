#include "report.h"

#include <cstdio>

#include "cli.h"

namespace qs::cli {

std::string formatBpv(uint64_t bytes, uint64_t voxels) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", voxels ? double(bytes) * 8.0 / double(voxels) : 0.0);
    return buf;
}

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
    if (st.mergesExact + st.mergesHeuristic + st.mergesWithoutMatch)
        os << "matching: " << st.mergesExact << " exact, " << st.mergesHeuristic << " heuristic, "
           << st.mergesWithoutMatch << " without match; " << st.matchedIntervals << " intervals moved up, "
           << st.absorbedGaps << " pinch-outs absorbed\n";
    os << "bytes: tree " << humanBytes(st.treeBytes) << " " << pct(st.treeBytes) << ", gstacks "
       << humanBytes(st.gstackBytes) << " " << pct(st.gstackBytes) << ", heightfield directory "
       << humanBytes(st.heightfieldDirBytes) << " " << pct(st.heightfieldDirBytes) << ", heightfield data "
       << humanBytes(st.heightfieldDataBytes) << " " << pct(st.heightfieldDataBytes) << ", palette "
       << humanBytes(st.paletteBytes) << " " << pct(st.paletteBytes) << "\n"
       << "total: " << humanBytes(st.totalBytes) << " = " << formatBpv(st.totalBytes, st.voxels) << " bpv\n";
    if (st.secondsTotal > 0) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "time: %.3f s total (sbr %.3f, sequences %.3f, tree %.3f, encode %.3f), %.1f M voxels/s on %u "
                      "threads; peak memory %s\n",
                      st.secondsTotal, st.secondsSbr, st.secondsSequences, st.secondsTree, st.secondsEncode,
                      st.voxels / st.secondsTotal / 1e6, st.threads, humanBytes(st.peakMemoryBytes).c_str());
        os << buf;
    }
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
            {"bytes",
             {{"tree", st.treeBytes},
              {"gstacks", st.gstackBytes},
              {"heightfield_directory", st.heightfieldDirBytes},
              {"heightfield_data", st.heightfieldDataBytes},
              {"palette", st.paletteBytes},
              {"total", st.totalBytes}}},
            {"bpv", st.bitsPerVoxel()},
            {"matching",
             {{"exact", st.mergesExact},
              {"heuristic", st.mergesHeuristic},
              {"without_match", st.mergesWithoutMatch},
              {"moved_up", st.matchedIntervals},
              {"absorbed", st.absorbedGaps}}},
            {"seconds",
             {{"total", st.secondsTotal},
              {"sbr", st.secondsSbr},
              {"sequences", st.secondsSequences},
              {"tree", st.secondsTree},
              {"encode", st.secondsEncode}}},
            {"peak_memory_bytes", st.peakMemoryBytes},
            {"threads", st.threads}};
}

}  // namespace qs::cli
