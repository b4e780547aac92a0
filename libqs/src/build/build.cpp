// QuadStack construction (paper §5.3 and §5.5), in the order of the pipeline:
//
// 1. SBR of the volume (sbr.cpp).
// 2. Every column's attribute sequence gets an id and the attribute values a palette
//    index (sequences.cpp).
// 3. One post-order traversal of the implicit quadtree does the top-down subdivision
//    and the bottom-up merge at once (tree.cpp).
// 4. The tree is laid out breadth-first; every interval's top refers to exactly one
//    stored heightfield or is inline (layout.cpp).
// 5. The stored heightfields are encoded in first-reference order (encode.cpp): the
//    output does not depend on thread count.
// 6. Subtrees whose stacks cost more than their voxels block-coded become brick leaves
//    (bricks.cpp, format 1.1), unless BuildOptions::brickLeaves is off.
#include <algorithm>

#include "internal.h"
#include "qs/detail/parallel.h"

namespace qs {

using namespace build_detail;

Expected<QuadStack> buildQuadStack(const VolumeView& volume, const BuildOptions& options, BuildStats* stats) {
    if (!volume.data()) return Status(ErrorCode::kInvalidArgument, "volume has no data");
    const auto t0 = Clock::now();
    SbrOptions so;
    so.threads = options.threads;
    QS_ASSIGN_OR_RETURN(Sbr sbr, buildSbr(volume, so));
    const double sbrSeconds = secondsSince(t0);
    auto result = buildQuadStack(sbr, options, stats);
    if (result && stats) {
        stats->secondsSbr = sbrSeconds;
        stats->secondsTotal = secondsSince(t0);
    }
    return result;
}

Expected<QuadStack> buildQuadStack(const Sbr& sbr, const BuildOptions& options, BuildStats* stats) {
    if (options.lossy.active()) {
        // Lossy: transform the SBR (qs/lossy.h), then build it exactly; heights then lie
        // on the quantiser's grid, which the block codec exploits.
        const auto tLossy = Clock::now();
        LossyReport report;
        QS_ASSIGN_OR_RETURN(Sbr transformed, applyLossy(sbr, options.lossy, &report, options.threads));
        BuildOptions exact = options;
        exact.lossy = {};
        if (options.lossy.maxError) {
            exact.heightfields.quantStep = uint32_t(std::min<uint64_t>(2 * uint64_t(options.lossy.maxError) + 1, UINT32_MAX));
            exact.heightfields.quantTop = sbr.dims().d;
        }
        const double secondsLossy = secondsSince(tLossy);
        auto result = buildQuadStack(transformed, exact, stats);
        if (result && stats) {
            stats->lossy = report;
            stats->secondsLossy = secondsLossy;
            stats->secondsTotal += secondsLossy;
        }
        return result;
    }
    const auto t0 = Clock::now();
    const Dims dims = sbr.dims();
    QS_RETURN_IF_ERROR(checkDims(dims, sbr.type()));
    if (sbr.columnStarts().size() != dims.columns() + 1)
        return Status(ErrorCode::kInvalidArgument, "SBR is empty or inconsistent with its dimensions");
    BuildStats st;
    st.threads = detail::resolveThreads(options.threads);
    st.columns = dims.columns();
    st.voxels = dims.voxels();
    st.sbrRuns = sbr.totalRuns();
    st.maxRunsPerColumn = sbr.maxRuns();

    try {
        // Palette and sequence ids.
        auto tSeq = Clock::now();
        std::vector<uint32_t> palette = buildPalette(sbr, options.threads);
        if (palette.size() >= layout::kWildcard)
            return Status(ErrorCode::kLimitExceeded, "too many distinct attribute values");
        std::vector<uint32_t> seqOfColumn, representative;
        buildSequenceIds(sbr, options.threads, seqOfColumn, representative);
        st.distinctSequences = representative.size();
        st.paletteSize = palette.size();
        st.secondsSequences = secondsSince(tSeq);

        // Not layered at all (every column its own sequence, bricks far smaller in sample
        // windows): one brick leaf, without the tree.
        if (options.brickLeaves && options.earlyBricks) {
            const auto tTrial = Clock::now();
            QS_ASSIGN_OR_RETURN(std::optional<QuadStack> root,
                                brickRootIfNotLayered(sbr, palette, st.distinctSequences, options));
            st.secondsTree = secondsSince(tTrial);
            if (root) {
                st.earlyBricks = true;
                addStructureStats(*root, st);
                st.secondsTotal = secondsSince(t0);
                if (stats) *stats = st;
                return std::move(*root);
            }
        }

        // Subdivision and merge.
        auto tTree = Clock::now();
        // Arenas own every build node and heightfield; pointers into them stay valid.
        std::vector<std::unique_ptr<Arena>> arenas;
        auto top = std::make_unique<Arena>();
        BNode* root = buildTree(sbr, options, std::move(seqOfColumn), std::move(representative), palette, *top, arenas);
        arenas.push_back(std::move(top));
        addMergeStats(arenas, st);
        st.secondsTree = secondsSince(tTree);

        // Layout and encoding.
        auto tEnc = Clock::now();
        TreeLayout tree;
        QS_RETURN_IF_ERROR(layoutTree(sbr, root, tree, st));
        VisitedRanges visited;
        if (options.brickLeaves) visited = visitedRanges(sbr, tree, options.threads);
        EncodedHeightfields hfs;
        QS_RETURN_IF_ERROR(encodeHeightfields(sbr, tree.stored, options, hfs, st));
        st.secondsEncode = secondsSince(tEnc);

        addSizeStats(tree, hfs, palette.size(), st);
        // Free the build structures before assembling (lower peak memory).
        arenas.clear();
        std::vector<uint32_t> paletteCopy = options.brickLeaves ? palette : std::vector<uint32_t>();
        QuadStack result = QuadStack::fromArrays(sbr.desc(), std::move(tree.nodes), std::move(tree.intervals),
                                                 std::move(hfs.records), std::move(hfs.data), std::move(palette));
        if (options.brickLeaves) {
            const auto tBricks = Clock::now();
            QS_ASSIGN_OR_RETURN(result, addBrickLeaves(std::move(result), sbr, paletteCopy, visited, options.threads));
            if (result.brickCount()) addStructureStats(result, st);
            st.secondsEncode += secondsSince(tBricks);
        }
        st.secondsTotal = secondsSince(t0);
        if (stats) *stats = st;
        return result;
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory while building the QuadStack");
    }
}

}  // namespace qs
