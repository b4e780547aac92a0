// Structural and invariant validation of a QuadStack (DESIGN §1; format-spec/quadstack-format.md
// §11.2 "Structural checks" and §10 "The invariant").
#include <algorithm>
#include <mutex>
#include <string>

#include "qs/detail/parallel.h"
#include "qs/quadstack.h"

namespace qs {

using layout::Rect;

namespace {

std::string rectString(const Rect& r) {
    return "(" + std::to_string(r.x0) + "," + std::to_string(r.y0) + " " + std::to_string(r.w) + "x" +
           std::to_string(r.h) + ")";
}

Status corrupt(std::string msg) { return {ErrorCode::kCorrupt, std::move(msg)}; }

}  // namespace

Status validateStructure(const QuadStack& q, uint64_t maxNodes) {
    const auto& s = q.sections();
    const Dims& dims = q.dims();
    QS_RETURN_IF_ERROR(checkDims(dims, q.type()));
    if (s.nodes.size() < 2) return corrupt("tree has no root node");
    if (s.heightfields.empty()) return corrupt("heightfield directory has no sentinel record");
    const uint64_t numNodes = s.nodes.size() - 1;
    const uint64_t numHf = s.heightfields.size() - 1;
    if (numNodes > maxNodes)
        return {ErrorCode::kLimitExceeded,
                "tree has " + std::to_string(numNodes) + " nodes, limit is " + std::to_string(maxNodes)};
    if (numNodes >= layout::kWildcard) return corrupt("tree has 2^32 - 1 nodes or more");
    const layout::Node& sentinel = s.nodes[numNodes];
    if (sentinel.firstChild != 0 || sentinel.firstInterval != s.intervals.size())
        return corrupt("tree sentinel must be {0, " + std::to_string(s.intervals.size()) + "}, found {" +
                       std::to_string(sentinel.firstChild) + ", " + std::to_string(sentinel.firstInterval) + "}");
    if (s.nodes[0].firstInterval != 0) return corrupt("node 0 must start at interval 0");
    for (uint64_t i = 0; i < numNodes; ++i)
        if (s.nodes[i + 1].firstInterval < s.nodes[i].firstInterval)
            return corrupt("node " + std::to_string(i) + ": interval range ends before it begins");
    // Palette.
    for (size_t i = 0; i < s.palette.size(); ++i) {
        if (s.palette[i] > attrMaxValue(q.type()))
            return corrupt("palette entry " + std::to_string(i) + " = " + std::to_string(s.palette[i]) +
                           " does not fit the attribute type " + std::string(attrTypeName(q.type())));
        if (i > 0 && s.palette[i] <= s.palette[i - 1])
            return corrupt("palette is not strictly ascending at entry " + std::to_string(i));
    }
    // Heightfield directory (the sentinel's offset is the data size, a multiple of 4).
    for (uint64_t i = 0; i <= numHf; ++i) {
        const auto& r = s.heightfields[i];
        if (r.flags != 0) return corrupt("heightfield " + std::to_string(i) + ": reserved flags are not zero");
        if (r.offset % 4) return corrupt("heightfield " + std::to_string(i) + ": payload offset is not 4-aligned");
        if (i < numHf && s.heightfields[i + 1].offset < r.offset)
            return corrupt("heightfield " + std::to_string(i) + ": payload offsets decrease");
    }
    if (s.heightfields[0].offset != 0)
        return corrupt("heightfield 0: payload offset " + std::to_string(s.heightfields[0].offset) +
                       " (the payloads start at 0)");
    const auto& hfSentinel = s.heightfields[numHf];
    if (hfSentinel.codec | hfSentinel.depth | hfSentinel.param | hfSentinel.base)
        return corrupt("heightfield directory sentinel: Codec, Depth, Param and Base must be zero");
    if (hfSentinel.offset != s.heightfieldData.size())
        return corrupt("heightfield directory sentinel offset " + std::to_string(hfSentinel.offset) +
                       " differs from the data size " + std::to_string(s.heightfieldData.size()));

    // Depth-first walk: every node reached exactly once through forward child links.
    // The stack holds at most 3 entries per level, and each node's rectangle travels
    // with it, so the walk needs one byte per node and four per heightfield.
    struct Entry {
        uint32_t node, depth;
        Rect rect;
    };
    std::vector<uint8_t> seen(numNodes, 0);
    std::vector<uint32_t> owner(numHf, UINT32_MAX);
    std::vector<Entry> stack{{0u, 0u, Rect{0, 0, dims.w, dims.h}}};
    uint32_t path[layout::kMaxDepth];
    Rect pathRect[layout::kMaxDepth];
    seen[0] = 1;
    while (!stack.empty()) {
        const Entry cur = stack.back();
        stack.pop_back();
        const uint32_t n = cur.node, depth = cur.depth;
        const Rect& r = cur.rect;
        path[depth] = n;
        pathRect[depth] = r;
        const layout::Node& node = s.nodes[n];
        const bool leaf = node.firstChild == 0;
        if (!leaf) {
            const uint32_t nc = layout::childCount(r);
            if (nc == 0) return corrupt("node " + std::to_string(n) + " covers one column but has children");
            if (node.firstChild <= n)
                return {ErrorCode::kTreeCycle, "node " + std::to_string(n) + ": child link " +
                                                   std::to_string(node.firstChild) + " does not point forward"};
            if (uint64_t(node.firstChild) + nc > numNodes)
                return corrupt("node " + std::to_string(n) + ": children " + std::to_string(node.firstChild) + ".." +
                               std::to_string(uint64_t(node.firstChild) + nc - 1) + " exceed the " +
                               std::to_string(numNodes) + " nodes");
            // Unreachable for a valid rectangle (each level halves it, so depth <= 32).
            if (depth + 1 >= layout::kMaxDepth) return corrupt("tree deeper than the maximum depth");
            for (uint32_t k = nc; k-- > 0;) {
                const uint32_t c = node.firstChild + k;
                if (seen[c]) return {ErrorCode::kTreeCycle, "node " + std::to_string(c) + " is reached twice"};
                seen[c] = 1;
                stack.push_back({c, depth + 1, layout::childRect(r, k)});
            }
        }
        for (uint32_t i = node.firstInterval; i < s.nodes[n + 1].firstInterval; ++i) {
            const layout::Interval& iv = s.intervals[i];
            if (iv.attr == layout::kWildcard) {
                if (leaf) return corrupt("interval " + std::to_string(i) + ": wildcard in leaf node " + std::to_string(n));
            } else if (iv.attr >= s.palette.size()) {
                return corrupt("interval " + std::to_string(i) + ": attribute index " + std::to_string(iv.attr) +
                               " outside the palette of " + std::to_string(s.palette.size()));
            }
            if (iv.top & layout::kInlineTop) continue;
            if (iv.top >= numHf)
                return corrupt("interval " + std::to_string(i) + ": heightfield " + std::to_string(iv.top) +
                               " outside the directory of " + std::to_string(numHf));
            const auto& hr = s.heightfields[iv.top];
            if (hr.depth > depth)
                return corrupt("interval " + std::to_string(i) + " at depth " + std::to_string(depth) +
                               " refers to heightfield " + std::to_string(iv.top) + " owned at depth " +
                               std::to_string(hr.depth));
            const uint32_t own = path[hr.depth];
            if (owner[iv.top] == own) continue;
            if (owner[iv.top] != UINT32_MAX)
                return corrupt("heightfield " + std::to_string(iv.top) + " is referenced from two different subtrees");
            owner[iv.top] = own;
            const Rect& orr = pathRect[hr.depth];
            const uint8_t* payload = s.heightfieldData.data() + hr.offset;
            const uint64_t size = s.heightfields[iv.top + 1].offset - hr.offset;
            // Messages are built only on failure: this runs once per heightfield.
            auto where = [&] { return "heightfield " + std::to_string(iv.top) + " over " + rectString(orr) + ": "; };
            Status st = validateHeightfield(hr, payload, size, orr.w, orr.h);
            if (!st) return st.withContext(where());
            const auto codec = static_cast<layout::HfCodec>(hr.codec);
            if (codec != layout::HfCodec::kBlock && hr.param != 0)
                return corrupt(where() + "Param must be 0 for codec " + std::to_string(hr.codec));
            // raw16 with an odd sample count ends with two padding bytes, which must be zero.
            if (codec == layout::HfCodec::kRaw16 && orr.area() % 2 && (payload[size - 1] | payload[size - 2]))
                return corrupt(where() + "raw16 padding bytes are not zero");
        }
    }
    for (uint64_t i = 0; i < numNodes; ++i)
        if (!seen[i]) return corrupt("node " + std::to_string(i) + " is not reachable from the root");
    for (uint64_t i = 0; i < numHf; ++i)
        if (owner[i] == UINT32_MAX) return corrupt("heightfield " + std::to_string(i) + " is not referenced");
    return Status::ok();
}

namespace {

// Per-column invariant walk. Returns false with a message on the first violation.
struct InvariantChecker {
    const QuadStack& q;
    const QuadStackSections& s;
    Rect path[layout::kMaxDepth];
    std::string error;

    uint32_t top(uint32_t i, uint32_t x, uint32_t y) const {
        const uint32_t t = s.intervals[i].top;
        if (t & layout::kInlineTop) return t & layout::kMaxInlineHeight;
        const auto& rec = s.heightfields[t];
        const Rect& r = path[rec.depth];
        return heightfieldSample(rec, s.heightfieldData.data() + rec.offset, r.w, x - r.x0, y - r.y0);
    }

    bool visit(uint32_t n, uint32_t depth, uint32_t x, uint32_t y, uint32_t lo, uint32_t hi) {
        const uint32_t b = s.nodes[n].firstInterval, e = s.nodes[n + 1].firstInterval;
        const uint32_t child = s.nodes[n].firstChild;
        auto descend = [&](uint32_t l, uint32_t h) {
            if (!child) {
                error = "node " + std::to_string(n) + " has no child to resolve z in [" + std::to_string(l) + ", " +
                        std::to_string(h) + ")";
                return false;
            }
            const uint32_t ci = layout::childIndexOf(path[depth], x, y);
            path[depth + 1] = layout::childRect(path[depth], ci);
            return visit(child + ci, depth + 1, x, y, l, h);
        };
        if (b == e) return descend(lo, hi);
        uint32_t prev = 0;
        for (uint32_t i = b; i < e; ++i) {
            const uint32_t t = top(i, x, y);
            if (t > q.dims().d) {
                error = "interval " + std::to_string(i) + " of node " + std::to_string(n) + " has top " +
                        std::to_string(t) + " above d = " + std::to_string(q.dims().d);
                return false;
            }
            if (t < prev) {
                error = "interval tops of node " + std::to_string(n) + " decrease at interval " + std::to_string(i) +
                        " (" + std::to_string(prev) + " then " + std::to_string(t) + ")";
                return false;
            }
            const uint32_t bottom = std::max(prev, lo), clipped = std::min(t, hi);
            if (clipped > bottom && s.intervals[i].attr == layout::kWildcard && !descend(bottom, clipped)) return false;
            prev = t;
        }
        if (prev < hi) {
            error = "node " + std::to_string(n) + " covers the column only up to " + std::to_string(prev) +
                    ", needs " + std::to_string(hi);
            return false;
        }
        if (depth == 0 && prev != q.dims().d) {
            error = "the root's last interval ends at " + std::to_string(prev) + ", not at d = " +
                    std::to_string(q.dims().d);
            return false;
        }
        return true;
    }
};

}  // namespace

Status validateInvariant(const QuadStack& q, unsigned threads) {
    const Dims& dims = q.dims();
    std::mutex mu;
    uint64_t firstBad = UINT64_MAX;
    std::string firstMsg;
    detail::parallelFor(dims.h, threads, [&](uint64_t yy) {
        InvariantChecker ch{q, q.sections(), {}, {}};
        const uint32_t y = uint32_t(yy);
        for (uint32_t x = 0; x < dims.w; ++x) {
            ch.path[0] = {0, 0, dims.w, dims.h};
            if (!ch.visit(0, 0, x, y, 0, dims.d)) {
                std::lock_guard lock(mu);
                const uint64_t c = uint64_t(y) * dims.w + x;
                if (c < firstBad) {
                    firstBad = c;
                    firstMsg = "column (" + std::to_string(x) + ", " + std::to_string(y) + "): " + ch.error;
                }
                return;
            }
        }
    });
    if (firstBad != UINT64_MAX) return {ErrorCode::kInvariantViolation, firstMsg};
    return Status::ok();
}

}  // namespace qs
