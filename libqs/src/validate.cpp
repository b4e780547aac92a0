// Structural and invariant validation of a QuadStack (docs/ARCHITECTURE.md §2; format-spec/quadstack-format.md
// §11.2 "Structural checks" and §10 "The invariant").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>

#include "qs/detail/brick_codec.h"
#include "qs/detail/parallel.h"
#include "qs/io.h"
#include "qs/quadstack.h"

namespace qs {

using layout::Rect;

namespace {

std::string rectString(const Rect& r) {
    return "(" + std::to_string(r.x0) + "," + std::to_string(r.y0) + " " + std::to_string(r.w) + "x" +
           std::to_string(r.h) + ")";
}

Status corrupt(std::string msg) { return {ErrorCode::kCorrupt, std::move(msg)}; }

// Empty when the range [bottom, top) that brick interval i holds at a column lies in its
// brick's z range (spec §10, I4); else what is wrong.
std::string brickRangeError(const QuadStackSections& s, uint32_t i, uint32_t bottom, uint32_t top) {
    const layout::BrickRecord& b = s.bricks[s.intervals[i].attr - layout::kBrickAttr];
    if (bottom >= b.z0 && top - b.z0 <= b.depth) return {};
    return "brick interval " + std::to_string(i) + " holds z in [" + std::to_string(bottom) + ", " + std::to_string(top) +
           ") outside its brick's [" + std::to_string(b.z0) + ", " + std::to_string(uint64_t(b.z0) + b.depth) + ")";
}

// Every voxel of every brick is a palette index (spec §10, I4): O(brick voxels).
Status checkBrickIndices(const QuadStack& q) {
    const auto& s = q.sections();
    if (s.bricks.empty()) return Status::ok();
    const std::vector<Rect> rects = q.nodeRects();
    for (uint64_t n = 0; n < q.nodeCount(); ++n)
        for (uint32_t i = s.nodes[n].firstInterval; i < s.nodes[n + 1].firstInterval; ++i) {
            if (!layout::isBrickAttr(s.intervals[i].attr)) continue;
            const uint32_t k = s.intervals[i].attr - layout::kBrickAttr;
            const Rect& r = rects[n];
            const detail::brick::BrickDims d{r.w, r.h, s.bricks[k].depth};
            const detail::brick::BrickView view(s.brickData.data() + s.bricks[k].offset, d, q.type());
            uint32_t v[detail::brick::kBlockVoxels];
            for (uint32_t bz = 0; bz < d.nbz(); ++bz)
                for (uint32_t by = 0; by < d.nby(); ++by)
                    for (uint32_t bx = 0; bx < d.nbx(); ++bx) {
                        view.decode(view.blockIndex(bx, by, bz), v);
                        for (uint32_t j = 0; j < detail::brick::kBlockVoxels; ++j) {
                            const uint32_t x = 4 * bx + (j & 3), y = 4 * by + ((j >> 2) & 3), z = 4 * bz + (j >> 4);
                            if (x >= d.w || y >= d.h || z >= d.d || v[j] < s.palette.size()) continue;
                            return {ErrorCode::kInvariantViolation,
                                    "brick " + std::to_string(k) + ", voxel (" + std::to_string(x) + ", " +
                                        std::to_string(y) + ", " + std::to_string(z) + "): palette index " +
                                        std::to_string(v[j]) + " outside the palette of " + std::to_string(s.palette.size())};
                        }
                    }
        }
    return Status::ok();
}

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

    // Brick directory (format 1.1, Brick_Intervals, spec §15.3): like the heightfield
    // directory, payload offsets (multiples of 8) from 0 to the data size, and each brick's
    // z range inside the volume.
    const uint64_t numBricks = q.brickCount();
    if (numBricks > layout::kMaxBricks)
        return corrupt("brick directory has " + std::to_string(numBricks) + " bricks (at most 2^31 - 1)");
    if (!s.bricks.empty()) {
        for (uint64_t i = 0; i <= numBricks; ++i) {
            const auto& b = s.bricks[i];
            const std::string where = "brick " + std::to_string(i) + ": ";
            if (b.offset % 8) return corrupt(where + "payload offset " + std::to_string(b.offset) + " is not 8-aligned");
            if (i < numBricks && s.bricks[i + 1].offset < b.offset) return corrupt(where + "payload offsets decrease");
            if (i == numBricks) break;
            if (b.depth == 0) return corrupt(where + "Depth is 0");
            if (uint64_t(b.z0) + b.depth > dims.d)
                return corrupt(where + "z range [" + std::to_string(b.z0) + ", " + std::to_string(uint64_t(b.z0) + b.depth) +
                               ") leaves the volume (d = " + std::to_string(dims.d) + ")");
        }
        if (s.bricks[0].offset != 0)
            return corrupt("brick 0: payload offset " + std::to_string(s.bricks[0].offset) + " (the payloads start at 0)");
        const auto& bs = s.bricks[numBricks];
        if (bs.z0 | bs.depth) return corrupt("brick directory sentinel: Z0 and Depth must be zero");
        if (bs.offset != s.brickData.size())
            return corrupt("brick directory sentinel offset " + std::to_string(bs.offset) + " differs from the data size " +
                           std::to_string(s.brickData.size()));
    }
    std::vector<uint8_t> named(numBricks, 0);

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
            } else if (layout::isBrickAttr(iv.attr)) {
                const uint64_t k = iv.attr - layout::kBrickAttr;
                if (k >= numBricks)
                    return corrupt("interval " + std::to_string(i) + ": brick index " + std::to_string(k) +
                                   " outside the brick directory of " + std::to_string(numBricks));
                if (named[k]) return corrupt("brick " + std::to_string(k) + " is named by two intervals");
                named[k] = 1;
                const auto& br = s.bricks[k];
                const std::span<const uint8_t> payload =
                    s.brickData.subspan(size_t(br.offset), size_t(s.bricks[k + 1].offset - br.offset));
                const std::string what = "brick " + std::to_string(k) + " over " + rectString(r) + " x [" +
                                         std::to_string(br.z0) + ", " + std::to_string(uint64_t(br.z0) + br.depth) + ")";
                if (Status st = detail::brick::checkBrick(payload, {r.w, r.h, br.depth}, q.type(), what); !st)
                    return corrupt(st.message());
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
            if (codec != layout::HfCodec::kBlock && codec != layout::HfCodec::kRice && hr.param != 0)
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
    for (uint64_t i = 0; i < numBricks; ++i)
        if (!named[i]) return corrupt("brick " + std::to_string(i) + " is not named by an interval");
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
            if (clipped > bottom && layout::isBrickAttr(s.intervals[i].attr)) {
                error = brickRangeError(s, i, bottom, clipped);
                if (!error.empty()) return false;
            }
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

namespace {

std::string columnsString(const Rect& r) {
    if (r.area() == 1) return "column (" + std::to_string(r.x0) + ", " + std::to_string(r.y0) + ")";
    return "columns (" + std::to_string(r.x0) + ", " + std::to_string(r.y0) + ") to (" +
           std::to_string(uint64_t(r.x0) + r.w - 1) + ", " + std::to_string(uint64_t(r.y0) + r.h - 1) + ")";
}

// The invariant over node rectangles. Where every top of a node is constant over its
// rectangle (inline, or a constant record), the node's check holds for all its columns
// at once and the z-range handed to each child is constant too, so the walk goes on per
// rectangle; only a node with a varying top is checked column by column (the same walk
// as InvariantChecker). The per-column work is counted against a budget, so the time
// is bounded by the file's size whatever its dimensions say.
struct RectWalker {
    const QuadStack& q;
    const QuadStackSections& s;
    unsigned threads;
    uint64_t budget, used = 0;
    Rect path[layout::kMaxDepth];
    Status status = Status::ok();

    // The top of interval i when it is the same at every column of r.
    std::optional<uint32_t> constantTop(uint32_t i) const {
        const uint32_t t = s.intervals[i].top;
        if (t & layout::kInlineTop) return t & layout::kMaxInlineHeight;
        const auto& rec = s.heightfields[t];
        if (static_cast<layout::HfCodec>(rec.codec) == layout::HfCodec::kConstant) return rec.base;
        return std::nullopt;
    }

    bool fail(ErrorCode code, const Rect& r, const std::string& msg) {
        status = Status(code, columnsString(r) + ": " + msg);
        return false;
    }

    bool walk(uint32_t n, uint32_t depth, uint32_t lo, uint32_t hi) {
        const Rect& r = path[depth];
        const uint32_t b = s.nodes[n].firstInterval, e = s.nodes[n + 1].firstInterval;
        for (uint32_t i = b; i < e; ++i)
            if (!constantTop(i)) return perColumn(n, depth, lo, hi);
        const uint32_t child = s.nodes[n].firstChild;
        auto descend = [&](uint32_t l, uint32_t h) {
            if (!child)
                return fail(ErrorCode::kInvariantViolation, r,
                            "node " + std::to_string(n) + " has no child to resolve z in [" + std::to_string(l) +
                                ", " + std::to_string(h) + ")");
            for (uint32_t k = 0; k < layout::childCount(r); ++k) {
                path[depth + 1] = layout::childRect(r, k);
                if (!walk(child + k, depth + 1, l, h)) return false;
            }
            return true;
        };
        if (b == e) return descend(lo, hi);
        uint32_t prev = 0;
        for (uint32_t i = b; i < e; ++i) {
            const uint32_t t = *constantTop(i);
            if (t > q.dims().d)
                return fail(ErrorCode::kInvariantViolation, r,
                            "interval " + std::to_string(i) + " of node " + std::to_string(n) + " has top " +
                                std::to_string(t) + " above d = " + std::to_string(q.dims().d));
            if (t < prev)
                return fail(ErrorCode::kInvariantViolation, r,
                            "interval tops of node " + std::to_string(n) + " decrease at interval " +
                                std::to_string(i) + " (" + std::to_string(prev) + " then " + std::to_string(t) + ")");
            const uint32_t bottom = std::max(prev, lo), clipped = std::min(t, hi);
            if (clipped > bottom && s.intervals[i].attr == layout::kWildcard && !descend(bottom, clipped)) return false;
            if (clipped > bottom && layout::isBrickAttr(s.intervals[i].attr)) {
                const std::string e = brickRangeError(s, i, bottom, clipped);
                if (!e.empty()) return fail(ErrorCode::kInvariantViolation, r, e);
            }
            prev = t;
        }
        if (prev < hi)
            return fail(ErrorCode::kInvariantViolation, r,
                        "node " + std::to_string(n) + " covers the column only up to " + std::to_string(prev) +
                            ", needs " + std::to_string(hi));
        if (depth == 0 && prev != q.dims().d)
            return fail(ErrorCode::kInvariantViolation, r,
                        "the root's last interval ends at " + std::to_string(prev) + ", not at d = " +
                            std::to_string(q.dims().d));
        return true;
    }

    // Every column of path[depth] through node n and its subtree (InvariantChecker).
    bool perColumn(uint32_t n, uint32_t depth, uint32_t lo, uint32_t hi) {
        const Rect r = path[depth];
        if (r.area() > budget - used) {
            status = Status(ErrorCode::kLimitExceeded,
                            "full validation would check more than " + std::to_string(budget) +
                                " columns under varying tops (" + columnsString(r) + " of node " + std::to_string(n) +
                                " alone has " + std::to_string(r.area()) + "), the limit for " +
                                std::to_string(q.coreBytes()) + " bytes of core sections; raise the work limit per "
                                "byte for a trusted file");
            return false;
        }
        used += r.area();
        std::mutex mu;
        uint64_t firstBad = UINT64_MAX;
        std::string firstMsg;
        auto row = [&](uint64_t yy) {
            InvariantChecker ch{q, s, {}, {}};
            std::copy(path, path + depth + 1, ch.path);
            const uint32_t y = r.y0 + uint32_t(yy);
            for (uint32_t x = r.x0; x - r.x0 < r.w; ++x) {
                ch.path[depth] = r;
                if (!ch.visit(n, depth, x, y, lo, hi)) {
                    std::lock_guard lock(mu);
                    const uint64_t c = uint64_t(yy) * r.w + (x - r.x0);
                    if (c < firstBad) {
                        firstBad = c;
                        firstMsg = "column (" + std::to_string(x) + ", " + std::to_string(y) + "): " + ch.error;
                    }
                    return;
                }
            }
        };
        // Small rectangles on the calling thread: starting workers costs more than they save.
        detail::parallelFor(r.h, r.area() < 4096 ? 1u : threads, row);
        if (firstBad != UINT64_MAX) {
            status = Status(ErrorCode::kInvariantViolation, firstMsg);
            return false;
        }
        return true;
    }
};

}  // namespace

Status validateInvariant(const QuadStack& q, unsigned threads) {
    return validateInvariant(q, threads, kDefaultValidationWorkPerByte);
}

Status validateInvariant(const QuadStack& q, unsigned threads, uint64_t maxWorkPerByte, uint64_t baseWork) {
    const Dims& dims = q.dims();
    uint64_t budget = 0;
    if (__builtin_mul_overflow(maxWorkPerByte, q.coreBytes(), &budget) ||
        __builtin_add_overflow(budget, baseWork, &budget))
        budget = UINT64_MAX;
    RectWalker w{q, q.sections(), threads, budget};
    w.path[0] = {0, 0, dims.w, dims.h};
    w.walk(0, 0, 0, dims.d);
    QS_RETURN_IF_ERROR(w.status);
    return checkBrickIndices(q);
}

// --- Field checks shared by the reader and the writers ----------------------------

Status checkNodata(std::optional<uint32_t> nodata, AttrType type) {
    if (nodata && *nodata > attrMaxValue(type))
        return {ErrorCode::kInvalidArgument, "nodata value " + std::to_string(*nodata) +
                                                 " does not fit the attribute type " +
                                                 std::string(attrTypeName(type)) + " (0.." +
                                                 std::to_string(attrMaxValue(type)) + ")"};
    return Status::ok();
}

Status checkAttributeTable(const AttributeTable& table, AttrType type) {
    const auto& entries = table.entries();
    for (size_t i = 0; i < entries.size(); ++i) {
        const AttributeInfo& e = entries[i];
        if (e.value > attrMaxValue(type))
            return {ErrorCode::kInvalidArgument, "attribute value " + std::to_string(e.value) +
                                                     " does not fit the attribute type " +
                                                     std::string(attrTypeName(type)) + " (0.." +
                                                     std::to_string(attrMaxValue(type)) + ")"};
        if (i > 0 && e.value <= entries[i - 1].value)
            return {ErrorCode::kInvalidArgument, "attribute entries are not strictly ascending by value (" +
                                                     std::to_string(entries[i - 1].value) + " then " +
                                                     std::to_string(e.value) + ")"};
    }
    return Status::ok();
}

Status checkGeoref(const Georeference& g) {
    for (size_t i = 0; i < g.voxelToCrs.size(); ++i)
        if (!std::isfinite(g.voxelToCrs[i])) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%g", g.voxelToCrs[i]);
            return {ErrorCode::kInvalidArgument, "Voxel_To_Crs has a non-finite entry (row " + std::to_string(i / 4) +
                                                     ", column " + std::to_string(i % 4) + ": " + buf + ")"};
        }
    const auto& m = g.voxelToCrs;
    if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
        return {ErrorCode::kInvalidArgument, "the last row of Voxel_To_Crs is not (0, 0, 0, 1)"};
    if (g.vertical != VerticalAxis::kUp && g.vertical != VerticalAxis::kDown)
        return {ErrorCode::kInvalidArgument, "Vertical_Axis is " + std::to_string(int(g.vertical)) +
                                                 " (expected 0 or 1)"};
    return Status::ok();
}

Status checkWritable(const QuadStack& q) {
    const Dims& d = q.dims();
    QS_RETURN_IF_ERROR(checkDims(d, q.type()));
    const ReadOptions limits;  // a file the default reader refuses is not written
    if (d.columns() > limits.maxColumns || d.d > limits.maxDepth)
        return {ErrorCode::kLimitExceeded, "dimensions " + std::to_string(d.w) + "x" + std::to_string(d.h) + "x" +
                                               std::to_string(d.d) + " exceed the reader's limits (" +
                                               std::to_string(limits.maxColumns) + " columns, depth " +
                                               std::to_string(limits.maxDepth) + ")"};
    QS_RETURN_IF_ERROR(checkNodata(q.nodata(), q.type()));
    QS_RETURN_IF_ERROR(checkAttributeTable(q.attributes(), q.type()).withContext("attribute table: "));
    if (q.georef()) QS_RETURN_IF_ERROR(checkGeoref(*q.georef()).withContext("georeference: "));
    return Status::ok();
}

}  // namespace qs
