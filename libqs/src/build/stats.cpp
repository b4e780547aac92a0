// QuadStack construction: the BuildStats the steps' results give (the timings and the
// per-step counts are filled by build.cpp and the steps themselves).
#include <algorithm>

#include "internal.h"

namespace qs::build_detail {

void addMergeStats(const std::vector<std::unique_ptr<Arena>>& arenas, BuildStats& st) {
    for (const auto& ap : arenas) {
        const Arena& a = *ap;
        st.mergesExact += a.mergesExact;
        st.mergesHeuristic += a.mergesHeuristic;
        st.mergesWithoutMatch += a.mergesWithoutMatch;
        st.matchedIntervals += a.matched;
        st.absorbedGaps += a.absorbed;
        st.collapsedNodes += a.collapsed;
        st.longestMatchedSequence = std::max(st.longestMatchedSequence, a.longestMatched);
    }
}

void addSizeStats(const TreeLayout& tree, const EncodedHeightfields& hfs, size_t paletteSize, BuildStats& st) {
    st.nodes = tree.nodes.size() - 1;
    st.intervals = tree.intervals.size();
    st.heightfields = tree.stored.size();
    st.treeBytes = tree.nodes.size() * sizeof(layout::Node);
    st.gstackBytes = tree.intervals.size() * sizeof(layout::Interval);
    st.heightfieldDirBytes = hfs.records.size() * sizeof(layout::HeightfieldRecord);
    st.heightfieldDataBytes = hfs.data.size();
    st.paletteBytes = paletteSize * sizeof(uint32_t);
    st.totalBytes = st.treeBytes + st.gstackBytes + st.heightfieldDirBytes + st.heightfieldDataBytes +
                    st.paletteBytes;
}

}  // namespace qs::build_detail
