#include <algorithm>

#include "qs/quadstack.h"

namespace qs {

BuildStats summarize(const QuadStack& q) {
    BuildStats st;
    const auto& s = q.sections();
    st.columns = q.dims().columns();
    st.voxels = q.dims().voxels();
    st.nodes = q.nodeCount();
    st.intervals = q.intervalCount();
    st.heightfields = q.heightfieldCount();
    st.paletteSize = s.palette.size();
    const auto rects = q.nodeRects();
    const auto depths = q.nodeDepths();
    for (uint64_t i = 0; i < st.nodes; ++i) {
        if (s.nodes[i].firstChild == 0) ++st.leaves;
        if (s.nodes[i].firstInterval == s.nodes[i + 1].firstInterval) ++st.emptyNodes;
        st.depth = std::max(st.depth, depths[i]);
    }
    std::vector<uint8_t> counted(st.heightfields, 0);
    const uint64_t rawBytes = q.dims().d <= 0xFFFF ? 2 : 4;
    // Heightfield areas come from their owning node: walk each node's path.
    for (uint64_t n = 0; n < st.nodes; ++n) {
        for (uint32_t i = s.nodes[n].firstInterval; i < s.nodes[n + 1].firstInterval; ++i) {
            const auto& iv = s.intervals[i];
            (iv.attr == layout::kWildcard ? st.wildcardIntervals : st.terminalIntervals)++;
            if (layout::isBrickAttr(iv.attr) && iv.attr - layout::kBrickAttr < q.brickCount())
                st.brickVoxels += rects[n].area() * s.bricks[iv.attr - layout::kBrickAttr].depth;
            if (iv.top & layout::kInlineTop) {
                ++st.inlineTops;
                continue;
            }
            if (iv.top >= st.heightfields || counted[iv.top]) continue;
            counted[iv.top] = 1;
            // The domain is the rectangle of n's ancestor at the record's depth.
            const uint32_t want = s.heightfields[iv.top].depth;
            uint64_t node = 0;
            for (uint32_t dd = 0; dd < want && s.nodes[node].firstChild; ++dd)
                node = s.nodes[node].firstChild + layout::childIndexOf(rects[node], rects[n].x0, rects[n].y0);
            const uint64_t area = rects[node].area();
            st.heightfieldSamples += area;
            st.rawHeightfieldBytes += area * rawBytes;
        }
    }
    st.treeBytes = s.nodes.size_bytes();
    st.gstackBytes = s.intervals.size_bytes();
    st.heightfieldDirBytes = s.heightfields.size_bytes();
    st.heightfieldDataBytes = s.heightfieldData.size_bytes();
    st.paletteBytes = s.palette.size_bytes();
    st.bricks = q.brickCount();
    for (uint64_t k = 0; k < st.bricks; ++k) {
        const uint8_t layout = s.brickData[size_t(s.bricks[k].offset) + 9];  // Layout, checked at load
        if (layout < 4) ++st.brickLayoutCount[layout];
    }
    st.brickDirBytes = s.bricks.size_bytes();
    st.brickDataBytes = s.brickData.size_bytes();
    st.totalBytes = st.treeBytes + st.gstackBytes + st.heightfieldDirBytes + st.heightfieldDataBytes + st.paletteBytes +
                    st.brickDirBytes + st.brickDataBytes;
    return st;
}

}  // namespace qs
