// Decoded copies of heightfields and bricks for the ray casters (qs/detail/decoded.h).
#include "qs/detail/decoded.h"

#include <algorithm>
#include <cstring>
#include <mutex>

#include "qs/codec.h"
#include "qs/detail/brick_codec.h"
#include "qs/detail/parallel.h"
#include "qs/inspect.h"

namespace qs::detail {

namespace {

bool isCoded(const layout::HeightfieldRecord& r) {
    return r.codec == uint8_t(layout::HfCodec::kBlock) || r.codec == uint8_t(layout::HfCodec::kRice);
}

// The payload offsets of the decoded data section (one more than records: its size), and
// whether any record is decoded.
struct Plan {
    std::vector<uint64_t> offsets;
    bool anyCoded = false;
    bool wide = false;  // raw32 instead of raw16
};

Plan planOf(const QuadStack& q, const std::vector<layout::Rect>& domains) {
    const auto& hfs = q.sections().heightfields;
    Plan p;
    p.wide = q.dims().d >= 65536u;
    const size_t n = hfs.empty() ? 0 : hfs.size() - 1;
    p.offsets.resize(n + 1, 0);
    uint64_t at = 0;
    for (size_t i = 0; i < n; ++i) {
        p.offsets[i] = at;
        uint64_t size = hfs[i + 1].offset - hfs[i].offset;
        if (isCoded(hfs[i]) && domains[i].w) {
            p.anyCoded = true;
            size = (domains[i].area() * (p.wide ? 4 : 2) + 3) / 4 * 4;
        }
        at += size;
    }
    p.offsets[n] = at;
    return p;
}

}  // namespace

uint64_t decodedHeightfieldBytes(const QuadStack& q) {
    const Plan p = planOf(q, heightfieldDomains(q));
    return q.sections().heightfields.size() * sizeof(layout::HeightfieldRecord) + p.offsets.back();
}

Expected<std::optional<DecodedHeightfields>> decodeHeightfields(const QuadStack& q, uint64_t budget,
                                                                unsigned threads) {
    const QuadStackSections& s = q.sections();
    const std::vector<layout::Rect> domains = heightfieldDomains(q);
    const Plan p = planOf(q, domains);
    const uint64_t bytes = s.heightfields.size() * sizeof(layout::HeightfieldRecord) + p.offsets.back();
    if (!p.anyCoded || bytes > budget) return std::optional<DecodedHeightfields>();
    DecodedHeightfields d;
    d.directory.assign(s.heightfields.begin(), s.heightfields.end());
    d.data.assign(size_t(p.offsets.back()), 0);
    const size_t n = d.directory.size() - 1;
    std::mutex failMutex;
    Status failure = Status::ok();
    parallelFor(n, threads, [&](uint64_t i) {
        const layout::HeightfieldRecord& rec = s.heightfields[i];
        const uint8_t* payload = s.heightfieldData.data() + rec.offset;
        const uint64_t size = s.heightfields[i + 1].offset - rec.offset;
        layout::HeightfieldRecord& out = d.directory[i];
        out.offset = p.offsets[i];
        uint8_t* dst = d.data.data() + p.offsets[i];
        if (!isCoded(rec) || !domains[i].w) {
            if (size) std::memcpy(dst, payload, size_t(size));
            return;
        }
        const layout::Rect& dom = domains[i];
        std::vector<uint32_t> heights(size_t(dom.area()));
        if (Status st = decodeHeightfield(rec, payload, size, dom.w, dom.h, heights); !st.isOk()) {
            std::lock_guard<std::mutex> lock(failMutex);
            if (failure.isOk()) failure = st.withContext("heightfield " + std::to_string(i) + ": ");
            return;
        }
        out.codec = uint8_t(p.wide ? layout::HfCodec::kRaw32 : layout::HfCodec::kRaw16);
        out.param = 0;
        out.flags = 0;
        out.base = 0;
        if (p.wide) {
            std::memcpy(dst, heights.data(), heights.size() * 4);
        } else {
            for (size_t k = 0; k < heights.size(); ++k) {
                const uint16_t v = uint16_t(heights[k]);
                std::memcpy(dst + 2 * k, &v, 2);
            }
        }
    });
    QS_RETURN_IF_ERROR(failure);
    d.directory.back().offset = p.offsets.back();
    return std::optional<DecodedHeightfields>(std::move(d));
}

std::vector<layout::Rect> brickRects(const QuadStack& q) {
    const QuadStackSections& s = q.sections();
    std::vector<layout::Rect> out(q.brickCount(), layout::Rect{0, 0, 0, 0});
    if (out.empty()) return out;
    const std::vector<layout::Rect> rects = q.nodeRects();
    for (uint64_t n = 0; n < q.nodeCount(); ++n)
        for (uint32_t i = s.nodes[n].firstInterval; i < s.nodes[n + 1].firstInterval; ++i)
            if (layout::isBrickAttr(s.intervals[i].attr)) out[s.intervals[i].attr - layout::kBrickAttr] = rects[n];
    return out;
}

uint32_t largestBrickIndex(const QuadStack& q, uint64_t b, const layout::Rect& rect) {
    const layout::BrickRecord& rec = q.sections().bricks[b];
    return brick::largestValue(brick::BrickView(q.sections().brickData.data() + rec.offset, {rect.w, rect.h, rec.depth}, q.type()));
}

void decodeBrick(const QuadStack& q, uint64_t b, const layout::Rect& rect, bool zFastest, std::vector<uint32_t>& out) {
    const QuadStackSections& s = q.sections();
    const layout::BrickRecord& rec = s.bricks[b];
    const brick::BrickDims dims{rect.w, rect.h, rec.depth};
    const brick::BrickView view(s.brickData.data() + rec.offset, dims, q.type());
    out.resize(size_t(uint64_t(dims.w) * dims.h * dims.d));
    // Blocks in their order (bx fastest, then by, then bz); edge blocks' padding is dropped.
    uint32_t v[brick::kBlockVoxels];
    const uint64_t nbx = dims.nbx(), nby = dims.nby();
    for (uint64_t block = 0; block < dims.blocks(); ++block) {
        view.decode(block, v);
        const uint32_t x0 = uint32_t(block % nbx) * 4, y0 = uint32_t(block / nbx % nby) * 4;
        const uint32_t z0 = uint32_t(block / (nbx * nby)) * 4;
        for (uint32_t j = 0; j < brick::kBlockVoxels; ++j) {
            const uint32_t x = x0 + (j & 3), y = y0 + ((j >> 2) & 3), z = z0 + (j >> 4);
            if (x >= dims.w || y >= dims.h || z >= dims.d) continue;
            const size_t at = zFastest ? (size_t(y) * dims.w + x) * dims.d + z : (size_t(z) * dims.h + y) * dims.w + x;
            out[at] = v[j];
        }
    }
}

}  // namespace qs::detail
