// Heightfield domains and the size breakdown of the paper's Table 2 (qs/inspect.h).
#include "qs/inspect.h"

#include <string>

namespace qs {

std::vector<layout::Rect> heightfieldDomains(const QuadStack& q) {
    const auto& s = q.sections();
    std::vector<layout::Rect> domains(q.heightfieldCount());
    const auto rects = q.nodeRects();
    const auto depths = q.nodeDepths();
    // parent[] lets each reference climb to the owning depth.
    std::vector<uint32_t> parent(q.nodeCount(), 0);
    for (uint64_t n = 0; n < q.nodeCount(); ++n) {
        const uint32_t c = s.nodes[n].firstChild;
        if (!c) continue;
        const uint32_t k = layout::childCount(rects[n]);
        for (uint32_t i = 0; i < k && c + i < parent.size(); ++i) parent[c + i] = uint32_t(n);
    }
    for (uint64_t n = 0; n < q.nodeCount(); ++n)
        for (uint32_t i = s.nodes[n].firstInterval; i < s.nodes[n + 1].firstInterval; ++i) {
            const uint32_t t = s.intervals[i].top;
            if ((t & layout::kInlineTop) || t >= domains.size() || domains[t].w) continue;
            uint64_t owner = n;
            for (uint32_t d = depths[n]; d > s.heightfields[t].depth && owner; --d) owner = parent[owner];
            domains[t] = rects[owner];
        }
    return domains;
}

Expected<SizeBreakdown> sizeBreakdown(const QuadStack& q) {
    const auto& s = q.sections();
    SizeBreakdown b;
    b.tree = s.nodes.size_bytes();
    b.gstacks = s.intervals.size_bytes();
    b.palette = s.palette.size_bytes();
    b.bricks = s.bricks.size_bytes() + s.brickData.size_bytes();
    b.directory = s.heightfields.size_bytes();
    b.payloads = s.heightfieldData.size_bytes();
    b.mipmaps = s.mipmaps.size_bytes();
    const uint64_t rawBytes = q.dims().d <= 0xFFFF ? 2 : 4;
    const auto domains = heightfieldDomains(q);
    for (uint64_t i = 0; i < domains.size(); ++i) {
        const auto& rec = s.heightfields[i];
        ++b.codecCount[codecSlot(rec.codec)];
        if (rec.codec == uint8_t(layout::HfCodec::kBlock) && rec.param < 5) ++b.blockSizeCount[rec.param];
        const layout::Rect& r = domains[i];
        if (!r.w) continue;
        b.samples += r.area();
        b.heightfieldsRaw += r.area() * rawBytes;
        const uint64_t size = s.heightfields[i + 1].offset - rec.offset;
        auto st = analyzeHeightfield(rec, s.heightfieldData.data() + rec.offset, size, r.w, r.h);
        if (!st) return st.status().withContext("heightfield " + std::to_string(i) + ": ");
        b.blockHeaders += st->headerBytes;
        b.blockAnchors += st->anchorBytes;
        // The Rice codec's heads and group records count as headers, its coded residuals
        // as residuals, like the block codec's.
        if (rec.codec == uint8_t(layout::HfCodec::kBlock) || rec.codec == uint8_t(layout::HfCodec::kRice))
            b.blockResiduals += st->residualBytes;
        else
            b.rawSamples += st->residualBytes;
        b.padding += st->guardBytes;
        b.blocks += st->blocks;
        b.blocksBilinear += st->blocksBilinear;
        b.blocksFlat += st->blocksFlat;
    }
    return b;
}

}  // namespace qs
