// QuadStack datasets — layering statistics of a volume, from its SBR (paper §4).
#include <algorithm>
#include <span>
#include <unordered_set>

#include "model.h"
#include "noise.h"

namespace qs::gen {

VolumeStats computeStats(const Sbr& sbr, std::optional<uint32_t> nodata) {
    VolumeStats st;
    st.dims = sbr.dims();
    st.type = sbr.type();
    st.sbrRuns = sbr.totalRuns();
    st.sbrCompactBytes = sbr.compactBytes();
    const uint64_t cols = sbr.dims().columns();
    if (cols == 0) return st;

    // Distinct values: a bitmap for the small values the families use, a sorted copy
    // otherwise.
    const std::vector<uint32_t>& attrs = sbr.attrArray();
    const uint32_t maxValue = attrs.empty() ? 0 : *std::max_element(attrs.begin(), attrs.end());
    std::vector<uint32_t> present;
    if (maxValue < (1u << 24)) {
        std::vector<uint8_t> seen(size_t(maxValue) + 1, 0);
        for (uint32_t v : attrs) seen[v] = 1;
        for (uint32_t v = 0; v <= maxValue; ++v)
            if (seen[v]) present.push_back(v);
    } else {
        present = attrs;
        std::sort(present.begin(), present.end());
        present.erase(std::unique(present.begin(), present.end()), present.end());
    }
    st.distinctValues = present.size();
    st.layers = st.distinctValues -
                ((nodata && std::binary_search(present.begin(), present.end(), *nodata)) ? 1 : 0);

    st.minRunsPerColumn = UINT32_MAX;
    for (uint64_t c = 0; c < cols; ++c) {
        const uint32_t n = sbr.runCount(c);
        st.minRunsPerColumn = std::min(st.minRunsPerColumn, n);
        st.maxRunsPerColumn = std::max(st.maxRunsPerColumn, n);
    }
    st.meanRunsPerColumn = double(st.sbrRuns) / double(cols);

    // Distinct value sequences, exactly: a set of column indices compared by content.
    auto seqHash = [&](uint64_t c) {
        uint64_t h = 0x5851F42D4C957F2Dull;
        for (uint32_t v : sbr.attrs(c)) h = detail::mix64(h ^ v);
        return size_t(h);
    };
    auto seqEqual = [&](uint64_t a, uint64_t b) {
        const auto sa = sbr.attrs(a), sb = sbr.attrs(b);
        return std::equal(sa.begin(), sa.end(), sb.begin(), sb.end());
    };
    std::unordered_set<uint64_t, decltype(seqHash), decltype(seqEqual)> sequences(1024, seqHash, seqEqual);
    for (uint64_t c = 0; c < cols; ++c) sequences.insert(c);
    st.distinctSequences = sequences.size();
    return st;
}

Expected<VolumeStats> familyStats(const GenParams& params) {
    QS_ASSIGN_OR_RETURN(std::unique_ptr<SlabSource> src, makeSource(params));
    SbrOptions so;
    so.threads = params.threads;
    QS_ASSIGN_OR_RETURN(Sbr sbr, buildSbr(*src, so));
    return computeStats(sbr, src->desc().nodata);
}

}  // namespace qs::gen
