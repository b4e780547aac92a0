// QuadStack construction, last step: brick leaves (format 1.1, feature Brick_Intervals;
// spec §15.3, format-spec/codec-brick.md).
//
// Where a volume is not layered, a subtree of stacks costs more than the voxels it
// describes. After the tree is built, one bottom-up pass decides per node whether to
// keep its gstack and subtree or to replace them by a leaf with a brick interval:
// its top is the inline top d (the leaf holds every z its parent hands it, whatever the
// parent's tops, so also a node with an empty gstack can become one), its brick the
// node's rectangle × the z range the node is asked for, over all its columns (read from
// the layout before its heightfields are encoded: visitedRanges); the
// brick's voxels are the volume's values (palette indices), also where a column does not
// visit the brick, which keeps blocks uniform. Exact either way.
//
// Cost of keeping: the node's records, its subtree's, and the heightfields owned in it
// (record and payload). Cost of a brick: a node, an interval, a BDIR record and the
// payload. The payload is estimated as the smaller of the block code's (the sizes of the
// volume's aligned 4 × 4 × 4 blocks in the z ranges of the nodes whose stacks a brick
// could beat, each encoded once (at most O(voxels)), weighted by their
// overlap with the brick, O(blocks) per tree level) and the column runs' (the SBR's runs
// in the node's columns and z range counted). Then, top-down, a chosen brick is encoded (in
// the smallest of the codec's payload layouts: block codes, packed values, a block
// dictionary, column runs) and kept only where it is smaller than the node's
// subtree of stacks; else its children are considered. So no region grows, and a file
// whose savings do not pay for the 1.1 sections stays a 1.0 file, byte for byte.
//
// A chosen leaf may cut flat slabs out of its z range: z slices of one value over the
// whole rectangle (a battery's current collectors and separator) become terminal
// intervals, which cost 8 bytes where a layer of blocks costs over a byte per block. The
// leaf's arrangements (one brick; bricks between the bottom and top slabs; a brick per gap
// between slabs) are each encoded and priced exactly, and the smallest is kept.
//
// Before the tree is built, brickRootIfNotLayered may give up on stacks: where nearly every
// column has a sequence of its own and four sample windows, built both ways, show bricks far
// smaller, the volume is one brick leaf at the root and the tree is never built (the
// battery family: the same QuadStack in about half the time and memory).
#include <algorithm>
#include <array>
#include <bit>
#include <optional>

#include "internal.h"
#include "qs/detail/brick_codec.h"
#include "qs/detail/parallel.h"

namespace qs::build_detail {

namespace {

namespace bk = detail::brick;

// Bytes the sections of the feature add to a file besides their records: FEAT, the BDIR
// sentinel, three directory entries and up to 63 bytes of padding after each section.
constexpr uint64_t kFeatureOverhead = 64 + 16 + 3 * 32 + 3 * 63;
constexpr uint64_t kBrickRecordBytes = sizeof(layout::Node) + sizeof(layout::Interval) + sizeof(layout::BrickRecord);

// The early give-up (brickRootIfNotLayered): tried on planes of at least kTrialMinColumns
// columns of which at least kTrialDistinctShare have a sequence of values of their own;
// taken where, in each of four windows of kTrialWindow² columns, the best brick leaf is at
// least kTrialMargin times smaller than the window's stacks.
constexpr uint64_t kTrialMinColumns = 128 * 128;
constexpr double kTrialDistinctShare = 0.9, kTrialMargin = 1.5, kTrialLayoutMargin = 1.25;
constexpr uint32_t kTrialWindow = 64;

// Palette indices of the SBR's voxels, one column at a time. Where it costs no more than
// the SBR's own arrays, every voxel's index is expanded once (x fastest, then y, then z, one
// or two bytes a voxel), and blocks and slices are read from there instead of searching runs.
class IndexColumns {
public:
    // dense: expand the indices where that is allowed (the blocks are read); else runs only.
    IndexColumns(const Sbr& sbr, const std::vector<uint32_t>& palette, unsigned threads, bool dense = true)
        : mSbr(sbr), mPalette(palette) {
        // u8 and u16 values: the palette index of every value by table.
        if (sbr.type() != AttrType::kU32) {
            mTable.assign(sbr.type() == AttrType::kU8 ? 256 : 65536, 0);
            for (size_t i = 0; i < palette.size(); ++i) mTable[palette[i]] = uint32_t(i);
        }
        const Dims d = sbr.dims();
        // A lossy SBR may hold empty runs (a top equal to the one below it).
        const auto& tops = sbr.topArray();
        const auto& starts = sbr.columnStarts();
        for (uint64_t c = 0; c + 1 < starts.size() && !mHasEmptyRuns; ++c)
            for (uint64_t r = starts[c]; r < starts[c + 1]; ++r)
                if (tops[r] == (r == starts[c] ? 0 : tops[r - 1])) mHasEmptyRuns = true;
        const uint32_t bytes = palette.size() <= 256 ? 1 : palette.size() <= 65536 ? 2 : 0;
        if (!dense || !bytes || d.voxels() * bytes > sbr.memoryBytes()) return;
        try {
            if (bytes == 1) mDense8.resize(size_t(d.voxels()));
            else mDense16.resize(size_t(d.voxels()));
        } catch (const std::bad_alloc&) {
            return;  // searched runs instead
        }
        // Plane by plane (z-major, as the blocks are read), per column of a row its next run
        // and the current run's index and top.
        const auto& attrs = sbr.attrArray();
        detail::parallelFor(d.h, threads, [&](uint64_t y) {
            std::vector<uint64_t> next(d.w);
            std::vector<uint32_t> top(d.w), idx(d.w);
            for (uint32_t x = 0; x < d.w; ++x) {
                const uint64_t r = starts[y * d.w + x];
                next[x] = r + 1, top[x] = tops[r], idx[x] = index(attrs[r]);
            }
            for (uint32_t z = 0; z < d.d; ++z) {
                const uint64_t row = (uint64_t(z) * d.h + y) * d.w;
                for (uint32_t x = 0; x < d.w; ++x) {
                    if (z >= top[x]) {
                        uint64_t r = next[x];
                        while (z >= tops[r]) ++r;  // empty runs of a lossy SBR
                        next[x] = r + 1, top[x] = tops[r], idx[x] = index(attrs[r]);
                    }
                    if (bytes == 1) mDense8[row + x] = uint8_t(idx[x]);
                    else mDense16[row + x] = uint16_t(idx[x]);
                }
            }
        });
    }
    // The 64 values of the block at (x0 + 4bx, y0 + 4by, z0 + 4bz) of a w × h × d brick
    // whose corner is (x0, y0, z0), edges clamped.
    void block(uint32_t x0, uint32_t y0, uint32_t z0, const bk::BrickDims& d, uint32_t bx, uint32_t by, uint32_t bz,
               uint32_t (&v)[bk::kBlockVoxels]) const {
        const uint32_t w = mSbr.dims().w;
        const uint64_t plane = uint64_t(w) * mSbr.dims().h;
        uint64_t zs[4];
        for (uint32_t lz = 0; lz < 4; ++lz) zs[lz] = z0 + std::min(4 * bz + lz, d.d - 1);
        for (uint32_t ly = 0; ly < 4; ++ly)
            for (uint32_t lx = 0; lx < 4; ++lx) {
                const uint32_t x = x0 + std::min(4 * bx + lx, d.w - 1), y = y0 + std::min(4 * by + ly, d.h - 1);
                const uint64_t c = uint64_t(y) * w + x;
                uint32_t* out = v + lx + 4 * ly;
                if (!mDense8.empty()) {
                    for (uint32_t lz = 0; lz < 4; ++lz) out[16 * lz] = mDense8[zs[lz] * plane + c];
                    continue;
                }
                if (!mDense16.empty()) {
                    for (uint32_t lz = 0; lz < 4; ++lz) out[16 * lz] = mDense16[zs[lz] * plane + c];
                    continue;
                }
                const auto tops = mSbr.tops(c);
                const auto attrs = mSbr.attrs(c);
                size_t r = size_t(std::upper_bound(tops.begin(), tops.end(), zs[0]) - tops.begin());
                uint32_t idx = index(attrs[std::min(r, tops.size() - 1)]);
                for (uint32_t lz = 0; lz < 4; ++lz) {
                    const uint32_t z = uint32_t(zs[lz]);
                    if (r < tops.size() && z >= tops[r]) {
                        while (r < tops.size() && z >= tops[r]) ++r;
                        idx = index(attrs[std::min(r, tops.size() - 1)]);
                    }
                    out[16 * lz] = idx;
                }
            }
    }

    // The aligned blocks bz0 <= bz < bz1 of the volume's column of blocks (bx, by), bottom
    // to top: f(bz, values), edges clamped; one pass up each voxel column's runs.
    template <typename F>
    void blockColumn(uint32_t bx, uint32_t by, uint32_t bz0, uint32_t bz1, F&& f) const {
        const Dims dims = mSbr.dims();
        const bk::BrickDims whole{dims.w, dims.h, dims.d};
        uint32_t v[bk::kBlockVoxels];
        if (!mDense8.empty() || !mDense16.empty()) {
            for (uint32_t bz = bz0; bz < bz1; ++bz) block(0, 0, 0, whole, bx, by, bz, v), f(bz, v);
            return;
        }
        // The 16 voxel columns' palette indices, run by run, then the blocks read from them.
        thread_local std::vector<uint32_t> column;
        column.resize(size_t(16) * dims.d);
        for (uint32_t k = 0; k < 16; ++k) {
            const uint64_t c = uint64_t(std::min(4 * by + k / 4, dims.h - 1)) * dims.w + std::min(4 * bx + k % 4, dims.w - 1);
            const auto tops = mSbr.tops(c);
            const auto attrs = mSbr.attrs(c);
            uint32_t* out = column.data() + size_t(k) * dims.d;
            const uint32_t zEnd = std::min(4 * bz1, dims.d);
            uint32_t z = 0;
            for (size_t r = 0; r < tops.size() && z < zEnd; ++r) {
                const uint32_t end = std::min(tops[r], zEnd);
                if (end > z) std::fill(out + z, out + end, index(attrs[r])), z = end;
            }
        }
        for (uint32_t bz = bz0; bz < bz1; ++bz) {
            for (uint32_t lz = 0; lz < 4; ++lz) {
                const uint32_t z = std::min(4 * bz + lz, dims.d - 1);
                for (uint32_t k = 0; k < 16; ++k) v[k + 16 * lz] = column[size_t(k) * dims.d + z];
            }
            f(bz, v);
        }
    }

    // The runs of column (x, y) over [z0, z1), z from z0 (a brick's column, layout 3).
    void columnRuns(uint32_t x, uint32_t y, uint32_t z0, uint32_t z1, std::vector<bk::Run>& out) const {
        out.clear();
        const uint64_t c = uint64_t(y) * mSbr.dims().w + x;
        const auto tops = mSbr.tops(c);
        const auto attrs = mSbr.attrs(c);
        // A lossy SBR may hold empty runs: skipped, and their neighbours merged.
        for (size_t r = size_t(std::upper_bound(tops.begin(), tops.end(), z0) - tops.begin());; ++r) {
            const uint32_t v = index(attrs[r]), last = std::min(tops[r], z1) - 1 - z0;
            if (!out.empty() && out.back().lastZ >= last) continue;  // empty
            if (!out.empty() && out.back().value == v) out.back().lastZ = last;
            else out.push_back({v, last});
            if (tops[r] >= z1) return;
        }
    }
    // The runs of rectangle r × [z0, z1) counted: in all, the most in one column and, where
    // asked for, their largest palette index.
    struct RunCount {
        uint64_t runs = 0;
        uint32_t most = 0, maxValue = 0;
        void add(const RunCount& o) { runs += o.runs, most = std::max(most, o.most), maxValue = std::max(maxValue, o.maxValue); }
    };
    RunCount countRow(const Rect& r, uint32_t y, uint32_t z0, uint32_t z1, bool values) const {
        RunCount count;
        std::vector<bk::Run> column;
        for (uint32_t x = r.x0; x < r.x0 + r.w; ++x) {
            uint32_t n = 0;
            if (mHasEmptyRuns) {
                columnRuns(x, y, z0, z1, column);
                n = uint32_t(column.size());
                if (values)
                    for (const bk::Run& run : column) count.maxValue = std::max(count.maxValue, run.value);
            } else {
                const uint64_t c = uint64_t(y) * mSbr.dims().w + x;
                const auto tops = mSbr.tops(c);
                const size_t first = size_t(std::upper_bound(tops.begin(), tops.end(), z0) - tops.begin());
                const size_t last = size_t(std::upper_bound(tops.begin() + first, tops.end(), z1 - 1) - tops.begin());
                n = uint32_t(last - first + 1);
                if (values)
                    for (size_t k = first; k <= last; ++k) count.maxValue = std::max(count.maxValue, index(mSbr.attrs(c)[k]));
            }
            count.runs += n, count.most = std::max(count.most, n);
        }
        return count;
    }
    static uint64_t runsBytes(const Rect& r, uint32_t z0, uint32_t z1, uint32_t valueBits, const RunCount& count) {
        const bk::RunsLayout l =
            bk::runsLayoutFor({r.w, r.h, z1 - z0}, valueBits, uint32_t(std::bit_width(count.most)), count.runs);
        return l.runBits() <= bk::kMaxRunBits ? l.total : UINT64_MAX;
    }
    // The size of a column-runs brick (layout 3) over rectangle r × [z0, z1): its runs
    // counted, values at the palette's bit width.
    uint64_t runsBrickBytes(const Rect& r, uint32_t z0, uint32_t z1) const {
        RunCount count;
        for (uint32_t y = r.y0; y < r.y0 + r.h; ++y) count.add(countRow(r, y, z0, z1, false));
        return runsBytes(r, z0, z1, uint32_t(std::bit_width(mPalette.size() - 1)), count);
    }
    // The payload encodeBrick writes for a brick of column runs alone (layout 3) over
    // rectangle r × [z0, z1), in bytes, from the runs counted (rows in parallel); UINT64_MAX
    // where that layout cannot hold it.
    uint64_t runsPayloadBytes(const Rect& r, uint32_t z0, uint32_t z1, unsigned threads) const {
        std::vector<RunCount> rows(r.h);
        detail::parallelFor(r.h, threads, [&](uint64_t row) { rows[row] = countRow(r, r.y0 + uint32_t(row), z0, z1, true); });
        RunCount count;
        for (const RunCount& row : rows) count.add(row);
        return runsBytes(r, z0, z1, uint32_t(std::bit_width(count.maxValue)), count);
    }

    // For z in [z0, z1): the palette index of slice z of rectangle r where every column of
    // r holds the same one there, else UINT32_MAX. O(columns × (z1 − z0)).
    std::vector<uint32_t> uniformSlices(const Rect& r, uint32_t z0, uint32_t z1) const {
        std::vector<uint32_t> slice(z1 - z0, UINT32_MAX);
        const uint32_t w = mSbr.dims().w;
        const uint64_t plane = uint64_t(w) * mSbr.dims().h;
        if (!mDense8.empty() || !mDense16.empty()) {
            // Slice by slice, rows contiguous: a mixed slice is known at its first difference.
            auto scan = [&](const auto* dense) {
                for (uint32_t z = z0; z < z1; ++z) {
                    const auto* base = dense + z * plane + uint64_t(r.y0) * w + r.x0;
                    const auto v = base[0];
                    bool same = true;
                    for (uint32_t y = 0; y < r.h && same; ++y) {
                        const auto* row = base + uint64_t(y) * w;
                        for (uint32_t x = 0; x < r.w; ++x)
                            if (row[x] != v) {
                                same = false;
                                break;
                            }
                    }
                    if (same) slice[z - z0] = uint32_t(v);
                }
            };
            if (!mDense8.empty()) scan(mDense8.data());
            else scan(mDense16.data());
            return slice;
        }
        // From the runs: the first column's values, then each further column checks only
        // the slices still uniform (after a few columns, the slabs alone).
        std::vector<uint32_t> open;  // slices still uniform, ascending
        open.reserve(z1 - z0);
        for (uint32_t y = r.y0; y < r.y0 + r.h; ++y)
            for (uint32_t x = r.x0; x < r.x0 + r.w; ++x) {
                const uint64_t c = uint64_t(y) * w + x;
                const auto tops = mSbr.tops(c);
                const auto attrs = mSbr.attrs(c);
                if (x == r.x0 && y == r.y0) {
                    size_t k = size_t(std::upper_bound(tops.begin(), tops.end(), z0) - tops.begin());
                    for (uint32_t z = z0; z < z1; ++z) {
                        while (z >= tops[k]) ++k;
                        slice[z - z0] = index(attrs[k]);
                        open.push_back(z);
                    }
                    continue;
                }
                if (open.empty()) return slice;
                size_t k = size_t(std::upper_bound(tops.begin(), tops.end(), open[0]) - tops.begin()), kept = 0;
                for (const uint32_t z : open) {
                    while (z >= tops[k]) ++k;
                    if (index(attrs[k]) == slice[z - z0]) open[kept++] = z;
                    else slice[z - z0] = UINT32_MAX;
                }
                open.resize(kept);
            }
        return slice;
    }

private:
    uint32_t index(uint32_t value) const {
        if (!mTable.empty()) return mTable[value];
        return uint32_t(std::lower_bound(mPalette.begin(), mPalette.end(), value) - mPalette.begin());
    }
    const Sbr& mSbr;
    const std::vector<uint32_t>& mPalette;
    std::vector<uint32_t> mTable;
    std::vector<uint8_t> mDense8;
    std::vector<uint16_t> mDense16;
    bool mHasEmptyRuns = false;
};

}  // namespace

// One pass down the layout per voxel column: a node is asked for the z range of the
// wildcard above it in that column (all of z at the root). The tops are read from the
// heightfields before they are encoded (stored[t] over its owner's rectangle).
VisitedRanges visitedRanges(const Sbr& sbr, const TreeLayout& tree, unsigned threads) {
    const Dims d = sbr.dims();
    const uint64_t n = tree.nodes.size() - 1;
    VisitedRanges out;
    out.lo.assign(n, UINT32_MAX);
    out.hi.assign(n, 0);
    const unsigned workers = unsigned(std::min<uint64_t>(detail::resolveThreads(threads), d.h));
    std::vector<std::vector<uint32_t>> los(workers, std::vector<uint32_t>(n, UINT32_MAX)), his(workers, std::vector<uint32_t>(n, 0));
    const auto& nodes = tree.nodes;
    const auto& intervals = tree.intervals;
    detail::parallelFor(workers, workers, [&](uint64_t wi) {
        std::vector<uint32_t>& L = los[wi];
        std::vector<uint32_t>& H = his[wi];
        Rect path[layout::kMaxDepth];
        auto top = [&](uint32_t i, uint32_t x, uint32_t y) {
            const uint32_t t = intervals[i].top;
            if (t & layout::kInlineTop) return t & layout::kMaxInlineHeight;
            const StoredHf& e = tree.stored[t];
            if (e.data) return (*e.data)[size_t(y - e.rect.y0) * e.rect.w + (x - e.rect.x0)];
            if (e.run != kNoRun) return sbr.tops(sbr.columnIndex(x, y))[e.run];  // a leaf's own tops
            return d.d;  // the shared top-d record
        };
        auto visit = [&](auto&& self, uint32_t node, uint32_t depth, uint32_t x, uint32_t y, uint32_t l, uint32_t h) -> void {
            L[node] = std::min(L[node], l);
            H[node] = std::max(H[node], h);
            const uint32_t b = nodes[node].firstInterval, e = nodes[node + 1].firstInterval;
            const uint32_t child = nodes[node].firstChild;
            auto descend = [&](uint32_t cl, uint32_t ch) {
                if (!child) return;
                const uint32_t ci = layout::childIndexOf(path[depth], x, y);
                path[depth + 1] = layout::childRect(path[depth], ci);
                self(self, child + ci, depth + 1, x, y, cl, ch);
            };
            if (b == e) return descend(l, h);
            uint32_t bottom = 0;
            for (uint32_t i = b; i < e && bottom < h; ++i) {
                const uint32_t t = top(i, x, y);
                const uint32_t z0 = std::max(bottom, l), z1 = std::min(t, h);
                if (z0 < z1 && intervals[i].attr == layout::kWildcard) descend(z0, z1);
                bottom = std::max(bottom, t);
            }
        };
        for (uint32_t y = uint32_t(wi); y < d.h; y += workers)
            for (uint32_t x = 0; x < d.w; ++x) {
                path[0] = {0, 0, d.w, d.h};
                visit(visit, 0, 0, x, y, 0, d.d);
            }
    });
    for (unsigned wi = 0; wi < workers; ++wi)
        for (uint64_t i = 0; i < n; ++i)
            out.lo[i] = std::min(out.lo[i], los[wi][i]), out.hi[i] = std::max(out.hi[i], his[wi][i]);
    return out;
}

namespace {

// The pieces of a brick leaf, bottom-up: slabs (one value over the whole rectangle, a
// terminal interval) and bricks.
struct Piece {
    uint32_t z1;     // top (exclusive)
    uint32_t value;  // palette index of a slab; UINT32_MAX for a brick
};
struct Kept {
    uint32_t node = 0;
    std::vector<Piece> pieces;  // bottom-up, ending at the leaf's top
    std::vector<layout::BrickRecord> recs;
    std::vector<std::vector<uint8_t>> payloads;  // one per brick piece, in z order
    // Per brick piece, the payload size of each layout alone (encoded in every layout only).
    std::vector<std::array<uint64_t, bk::kLayoutCount>> layoutBytes;
};

Status encodeRange(const IndexColumns& columns, AttrType type, unsigned threads, const Rect& r, uint32_t z0, uint32_t z1,
                   std::vector<uint8_t>& payload, uint32_t layouts, std::array<uint64_t, bk::kLayoutCount>* layoutBytes) {
    const bk::BrickDims bd{r.w, r.h, z1 - z0};
    const bk::ColumnGather runs = [&](uint32_t x, uint32_t y, std::vector<bk::Run>& out) {
        columns.columnRuns(r.x0 + x, r.y0 + y, z0, z1, out);
    };
    return bk::encodeBrick(
        bd, type,
        [&](uint32_t bx, uint32_t by, uint32_t bz, uint32_t (&v)[bk::kBlockVoxels]) {
            columns.block(r.x0, r.y0, z0, bd, bx, by, bz, v);
        },
        threads, payload, layouts, &runs, layoutBytes);
}

// A leaf of `pieces` over rectangle r from z0: its bricks encoded, its cost (node,
// intervals, brick records and payloads).
Status makeLeaf(const IndexColumns& columns, AttrType type, unsigned threads, const Rect& r, uint32_t z0,
                std::vector<Piece> pieces, Kept& out, uint64_t& cost, uint32_t layouts = bk::kAllLayouts) {
    out = {0, std::move(pieces), {}, {}, {}};
    cost = sizeof(layout::Node) + sizeof(layout::Interval) * out.pieces.size();
    uint32_t bottom = z0;
    for (const Piece& p : out.pieces) {
        if (p.value == UINT32_MAX) {
            std::vector<uint8_t> payload;
            std::array<uint64_t, bk::kLayoutCount> sizes{};
            QS_RETURN_IF_ERROR(encodeRange(columns, type, threads, r, bottom, p.z1, payload, layouts, &sizes));
            if (layouts == bk::kAllLayouts) out.layoutBytes.push_back(sizes);
            cost += sizeof(layout::BrickRecord) + payload.size();
            out.recs.push_back({bottom, p.z1 - bottom, 0});
            out.payloads.push_back(std::move(payload));
        }
        bottom = p.z1;
    }
    return Status::ok();
}

// The cost makeLeaf gives `pieces` when each brick is written in the column-runs layout
// alone, from the runs counted, nothing encoded; UINT64_MAX where a brick cannot be.
uint64_t columnRunsLeafCost(const IndexColumns& columns, const Rect& r, uint32_t z0, const std::vector<Piece>& pieces,
                            unsigned threads) {
    uint64_t cost = sizeof(layout::Node) + sizeof(layout::Interval) * pieces.size();
    uint32_t bottom = z0;
    for (const Piece& p : pieces) {
        if (p.value == UINT32_MAX) {
            const uint64_t bytes = columns.runsPayloadBytes(r, bottom, p.z1, threads);
            if (bytes == UINT64_MAX) return UINT64_MAX;
            cost += sizeof(layout::BrickRecord) + bytes;
        }
        bottom = p.z1;
    }
    return cost;
}

// The smallest brick leaf over r × [z0, z1): one brick; the bottom and top slabs cut out
// with one brick between them; every slab cut out (a brick per gap). Each arrangement is
// priced exactly (encoded in the smallest of `layouts`, or its runs counted where that is
// the column runs alone); ties to the fewer pieces.
Status bestLeaf(const IndexColumns& columns, AttrType type, unsigned threads, const Rect& r, uint32_t z0, uint32_t z1,
                Kept& best, uint64_t& bestCost, uint32_t layouts = bk::kAllLayouts) {
    // The arrangements: one brick; the bottom and top slabs cut out; every slab cut out.
    std::vector<std::vector<Piece>> arrangements{{{z1, UINT32_MAX}}};
    // Slabs: maximal runs of uniform slices of one value.
    const std::vector<uint32_t> slice = columns.uniformSlices(r, z0, z1);
    std::vector<Piece> split;  // every slab cut out
    for (uint32_t z = z0; z < z1; ++z) {
        const uint32_t v = slice[z - z0];
        if (!split.empty() && split.back().value == v) ++split.back().z1;
        else split.push_back({z + 1, v});
    }
    auto isBrickPiece = [](const Piece& p) { return p.value == UINT32_MAX; };
    const auto firstGap = std::find_if(split.begin(), split.end(), isBrickPiece);
    if (split.size() > 1 && firstGap != split.end()) {
        // Only the bottom and top slabs cut out: one brick from the first gap to the last.
        const auto lastGap = std::find_if(split.rbegin(), split.rend(), isBrickPiece).base() - 1;
        std::vector<Piece> ends(split.begin(), firstGap);
        ends.push_back({lastGap->z1, UINT32_MAX});
        ends.insert(ends.end(), lastGap + 1, split.end());
        // Each arrangement once: `ends` of one piece is the whole brick, `split` of as
        // many pieces as `ends` is `ends`.
        const bool sameAsEnds = split.size() == ends.size();
        if (ends.size() > 1) arrangements.push_back(std::move(ends));
        if (!sameAsEnds) arrangements.push_back(std::move(split));
    }
    // Column runs alone are priced from the counted runs, and only the smallest is encoded;
    // otherwise each arrangement is encoded. Ties go to the earlier (fewer pieces).
    if (layouts == 1u << uint32_t(bk::PayloadLayout::kColumnRuns)) {
        size_t pick = 0;
        uint64_t pickCost = UINT64_MAX;
        bool priced = true;
        for (size_t a = 0; a < arrangements.size() && priced; ++a) {
            const uint64_t c = columnRunsLeafCost(columns, r, z0, arrangements[a], threads);
            priced = c != UINT64_MAX;
            if (c < pickCost) pick = a, pickCost = c;
        }
        if (priced) return makeLeaf(columns, type, threads, r, z0, std::move(arrangements[pick]), best, bestCost, layouts);
    }
    for (size_t a = 0; a < arrangements.size(); ++a) {
        Kept leaf;
        uint64_t cost = 0;
        QS_RETURN_IF_ERROR(makeLeaf(columns, type, threads, r, z0, std::move(arrangements[a]), leaf, cost, layouts));
        if (a == 0 || cost < bestCost) best = std::move(leaf), bestCost = cost;
    }
    return Status::ok();
}

}  // namespace

Expected<QuadStack> addBrickLeaves(QuadStack q, const Sbr& sbr, const std::vector<uint32_t>& palette,
                                   const VisitedRanges& visited, unsigned threads) {
    const auto& s = q.sections();
    const uint64_t n = q.nodeCount();
    const Dims d = q.dims();
    const AttrType type = q.type();
    if (n == 0 || palette.empty()) return q;
    const std::vector<Rect> rects = q.nodeRects();
    const std::vector<uint32_t> depths = q.nodeDepths();
    std::vector<uint32_t> parent(n, 0);
    for (uint64_t i = 0; i < n; ++i)
        if (const uint32_t c = s.nodes[i].firstChild)
            for (uint32_t k = 0; k < layout::childCount(rects[i]); ++k) parent[c + k] = uint32_t(i);
    auto ancestorAt = [&](uint32_t node, uint32_t depth) {
        while (depths[node] > depth) node = parent[node];
        return node;
    };
    const uint64_t numHf = q.heightfieldCount();
    auto hfBytes = [&](uint32_t r) { return sizeof(layout::HeightfieldRecord) + (s.heightfields[r + 1].offset - s.heightfields[r].offset); };
    std::vector<uint32_t> hfOwner(numHf, UINT32_MAX);
    for (uint64_t i = 0; i < n; ++i)
        for (uint32_t k = s.nodes[i].firstInterval; k < s.nodes[i + 1].firstInterval; ++k) {
            const uint32_t t = s.intervals[k].top;
            if (!(t & layout::kInlineTop) && hfOwner[t] == UINT32_MAX) hfOwner[t] = ancestorAt(uint32_t(i), s.heightfields[t].depth);
        }

    // Stack cost of every subtree (exact), children after parents in the layout.
    std::vector<uint64_t> stack(n, 0);
    for (uint64_t i = 0; i < n; ++i)
        stack[i] = sizeof(layout::Node) + sizeof(layout::Interval) * (s.nodes[i + 1].firstInterval - s.nodes[i].firstInterval);
    for (uint64_t r = 0; r < numHf; ++r)
        if (hfOwner[r] != UINT32_MAX) stack[hfOwner[r]] += hfBytes(uint32_t(r));
    for (uint64_t i = n; i-- > 1;) stack[parent[i]] += stack[i];

    if (visited.lo.size() != n || visited.hi.size() != n)
        return Status(ErrorCode::kInvalidArgument, "brick leaves: the visited ranges are not those of this tree");
    const std::vector<uint32_t>& zlo = visited.lo;
    const std::vector<uint32_t>& zhi = visited.hi;

    // A block costs at least 1.25 bytes (its header and its share of a group offset), so a
    // brick over a node's voxels costs at least 1.25 bytes per 64 of them: where that and the
    // brick's records are no less than the node's stacks, the block estimate cannot win
    // (keeping costs at most the stacks) and is not needed. On layered volumes that is almost
    // every node: only the block columns under the others are encoded.
    const IndexColumns columns(sbr, palette, threads);
    const bk::BrickDims whole{d.w, d.h, d.d};
    auto blocksLowerBound = [&](uint64_t i) {
        return 1.25 * double(rects[i].area()) * double(zhi[i] - zlo[i]) / 64.0 + double(bk::kHeaderBytes + 16);
    };
    auto candidate = [&](uint64_t i) { return zlo[i] < zhi[i] && stack[i] > kBrickRecordBytes + bk::kHeaderBytes; };
    // Per column of blocks, the blocks [needLo, needHi) in z that those nodes cover.
    std::vector<uint8_t> needBlocks(n, 0);
    const size_t blockColumns = size_t(uint64_t(whole.nbx()) * whole.nby());
    std::vector<uint32_t> needLo(blockColumns, UINT32_MAX), needHi(blockColumns, 0);
    for (uint64_t i = 0; i < n; ++i) {
        // 0.999: a margin for the rounding of the estimate's sum, which only computes more.
        if (!candidate(i) || double(kBrickRecordBytes) + 0.999 * blocksLowerBound(i) >= double(stack[i])) continue;
        needBlocks[i] = 1;
        const Rect& r = rects[i];
        const uint32_t bz0 = zlo[i] / 4, bz1 = (zhi[i] - 1) / 4 + 1;
        for (uint32_t by = r.y0 / 4; by <= (r.y0 + r.h - 1) / 4; ++by)
            for (uint32_t bx = r.x0 / 4; bx <= (r.x0 + r.w - 1) / 4; ++bx) {
                const size_t c = size_t(uint64_t(by) * whole.nbx() + bx);
                needLo[c] = std::min(needLo[c], bz0), needHi[c] = std::max(needHi[c], bz1);
            }
    }
    // The size of each aligned 4 × 4 × 4 block of those columns (header, payload, its
    // share of a group offset), encoded once.
    std::vector<float> blockBytes(size_t(whole.blocks()));
    const bk::SizeTable& sizes = bk::sizeTable(type);
    detail::parallelFor(whole.nby(), threads, [&](uint64_t by) {
        std::vector<uint8_t> scratch;
        for (uint32_t bx = 0; bx < whole.nbx(); ++bx) {
            const size_t c = size_t(by * whole.nbx() + bx);
            if (needLo[c] >= needHi[c]) continue;
            columns.blockColumn(bx, uint32_t(by), needLo[c], needHi[c], [&](uint32_t bz, const uint32_t (&v)[bk::kBlockVoxels]) {
                scratch.clear();
                const uint8_t h = bk::encodeBlock(v, type, scratch);
                blockBytes[size_t((uint64_t(bz) * whole.nby() + by) * whole.nbx() + bx)] = 1.25f + float(sizes.size[h]);
            });
        }
    });
    auto estimate = [&](const Rect& r, uint32_t z0, uint32_t z1) {
        double sum = 0;
        for (uint32_t bz = z0 / 4; bz <= (z1 - 1) / 4; ++bz) {
            const double fz = double(std::min(z1, 4 * bz + 4) - std::max(z0, 4 * bz)) / 4;
            for (uint32_t by = r.y0 / 4; by <= (r.y0 + r.h - 1) / 4; ++by) {
                const double fy = double(std::min(r.y0 + r.h, 4 * by + 4) - std::max(r.y0, 4 * by)) / 4;
                for (uint32_t bx = r.x0 / 4; bx <= (r.x0 + r.w - 1) / 4; ++bx) {
                    const double fx = double(std::min(r.x0 + r.w, 4 * bx + 4) - std::max(r.x0, 4 * bx)) / 4;
                    sum += fx * fy * fz * blockBytes[size_t((uint64_t(bz) * whole.nby() + by) * whole.nbx() + bx)];
                }
            }
        }
        return uint64_t(sum) + bk::kHeaderBytes + 16;
    };
    // Where columns hold long runs, a brick of column runs (layout 3) beats the blocks:
    // its size, counted exactly but for the values' bit width, of every candidate.
    std::vector<uint64_t> runsBytes(n, UINT64_MAX);
    detail::parallelFor(n, threads, [&](uint64_t i) {
        if (candidate(i)) runsBytes[i] = columns.runsBrickBytes(rects[i], zlo[i], zhi[i]);
    });

    // Bottom-up: the estimated best of keeping (with the children's best) and a brick.
    std::vector<uint64_t> best(n, 0);
    std::vector<uint8_t> chosen(n, 0);
    for (uint64_t i = n; i-- > 0;) {
        uint64_t keep = stack[i];
        if (const uint32_t c = s.nodes[i].firstChild) {
            for (uint32_t k = 0; k < layout::childCount(rects[i]); ++k) keep -= stack[c + k] - best[c + k];
        }
        best[i] = keep;
        if (!candidate(i)) continue;
        const uint64_t blocks = needBlocks[i] ? estimate(rects[i], zlo[i], zhi[i]) : UINT64_MAX - kBrickRecordBytes;
        const uint64_t brick = kBrickRecordBytes + std::min(blocks, runsBytes[i]);
        if (brick < keep) best[i] = brick, chosen[i] = 1;
    }

    // Top-down: encode the chosen bricks; keep one only where it beats its stacks. A brick
    // leaf may also cut the flat slabs out of its z range (slices of one value over the
    // whole rectangle, such as a battery's current collectors): each slab becomes a
    // terminal interval and the rest one brick per gap between slabs, or one brick between
    // the bottom and top slabs. Every arrangement is priced exactly; the smallest is kept
    // (ties to the fewer pieces).
    //
    // In waves: the chosen nodes that no chosen ancestor's brick covers are encoded in
    // parallel, a leaf to a thread (one leaf gets every thread); a node whose brick loses
    // hands its children to the next wave. Kept leaves are sorted by node below, so the
    // result does not depend on the thread count.
    std::vector<Kept> kept;
    std::vector<uint8_t> isBrick(n, 0), removed(n, 0);
    uint64_t saved = 0;
    std::vector<uint32_t> todo{0}, wave;
    while (!todo.empty()) {
        wave.clear();
        while (!todo.empty()) {
            const uint32_t i = todo.back();
            todo.pop_back();
            if (chosen[i]) {
                wave.push_back(i);
            } else if (const uint32_t c = s.nodes[i].firstChild) {
                for (uint32_t k = layout::childCount(rects[i]); k-- > 0;) todo.push_back(c + k);
            }
        }
        std::vector<Kept> leaves(wave.size());
        std::vector<uint64_t> costs(wave.size(), 0);
        std::vector<Status> errors(wave.size());
        const unsigned inner = wave.size() == 1 ? threads : 1;
        detail::parallelFor(wave.size(), threads, [&](uint64_t j) {
            const uint32_t i = wave[j];
            errors[j] = bestLeaf(columns, type, inner, rects[i], zlo[i], zhi[i], leaves[j], costs[j]);
            leaves[j].node = i;
        });
        for (size_t j = 0; j < wave.size(); ++j) {
            QS_RETURN_IF_ERROR(errors[j]);
            const uint32_t i = wave[j];
            if (costs[j] < stack[i]) {
                saved += stack[i] - costs[j];
                isBrick[i] = 1;
                kept.push_back(std::move(leaves[j]));
            } else if (const uint32_t c = s.nodes[i].firstChild) {
                for (uint32_t k = layout::childCount(rects[i]); k-- > 0;) todo.push_back(c + k);
            }
        }
    }
    uint64_t brickCount = 0;
    for (const Kept& k : kept) brickCount += k.recs.size();
    if (kept.empty() || saved <= kFeatureOverhead || brickCount > layout::kMaxBricks) return q;

    // Rebuild the arrays without the bricks' subtrees, in the same (breadth-first) order.
    std::vector<uint32_t> newNode(n, UINT32_MAX);
    uint32_t count = 0;
    for (uint64_t i = 0; i < n; ++i) {
        if (i && (removed[parent[i]] || isBrick[parent[i]])) removed[i] = 1;
        if (!removed[i]) newNode[i] = count++;
    }
    std::vector<uint8_t> hfUsed(numHf, 0);
    for (uint64_t i = 0; i < n; ++i) {
        if (removed[i]) continue;
        if (isBrick[i]) continue;
        for (uint32_t k = s.nodes[i].firstInterval; k < s.nodes[i + 1].firstInterval; ++k)
            if (!(s.intervals[k].top & layout::kInlineTop)) hfUsed[s.intervals[k].top] = 1;
    }
    std::vector<uint32_t> newHf(numHf, UINT32_MAX);
    std::vector<layout::HeightfieldRecord> records;
    std::vector<uint8_t> hfData;
    for (uint64_t r = 0; r < numHf; ++r) {
        if (!hfUsed[r]) continue;
        newHf[r] = uint32_t(records.size());
        layout::HeightfieldRecord rec = s.heightfields[r];
        rec.offset = hfData.size();
        records.push_back(rec);
        hfData.insert(hfData.end(), s.heightfieldData.begin() + long(s.heightfields[r].offset),
                      s.heightfieldData.begin() + long(s.heightfields[r + 1].offset));
    }
    records.push_back({0, 0, 0, 0, 0, hfData.size()});
    std::sort(kept.begin(), kept.end(), [](const Kept& a, const Kept& b) { return a.node < b.node; });
    std::vector<uint32_t> keptOf(n, UINT32_MAX), firstBrick(kept.size(), 0);
    std::vector<layout::BrickRecord> bricks;
    std::vector<uint8_t> brickData;
    for (size_t j = 0; j < kept.size(); ++j) {
        Kept& k = kept[j];
        keptOf[k.node] = uint32_t(j);
        firstBrick[j] = uint32_t(bricks.size());
        for (size_t b = 0; b < k.recs.size(); ++b) {
            k.recs[b].offset = brickData.size();
            bricks.push_back(k.recs[b]);
            brickData.insert(brickData.end(), k.payloads[b].begin(), k.payloads[b].end());
        }
    }
    bricks.push_back({0, 0, brickData.size()});
    auto topWord = [&](uint32_t t) { return (t & layout::kInlineTop) ? t : newHf[t]; };
    std::vector<layout::Node> nodes;
    std::vector<layout::Interval> intervals;
    for (uint64_t i = 0; i < n; ++i) {
        if (removed[i]) continue;
        const uint32_t c = s.nodes[i].firstChild;
        nodes.push_back({isBrick[i] || !c ? 0u : newNode[c], uint32_t(intervals.size())});
        if (isBrick[i]) {
            // The last piece's top is the inline top d: the leaf holds whatever its parent
            // hands it above its last slab or brick's bottom.
            const Kept& k = kept[keptOf[i]];
            uint32_t brick = firstBrick[keptOf[i]];
            for (size_t p = 0; p < k.pieces.size(); ++p) {
                const uint32_t top = p + 1 == k.pieces.size() ? d.d : k.pieces[p].z1;
                const uint32_t attr = k.pieces[p].value == UINT32_MAX ? layout::kBrickAttr + brick++ : k.pieces[p].value;
                intervals.push_back({attr, layout::kInlineTop | top});
            }
            continue;
        }
        for (uint32_t k = s.nodes[i].firstInterval; k < s.nodes[i + 1].firstInterval; ++k)
            intervals.push_back({s.intervals[k].attr, topWord(s.intervals[k].top)});
    }
    nodes.push_back({0, uint32_t(intervals.size())});
    QuadStack out = QuadStack::fromArrays(q.desc(), std::move(nodes), std::move(intervals), std::move(records),
                                          std::move(hfData), std::vector<uint32_t>(s.palette.begin(), s.palette.end()));
    out.setBricks(std::move(bricks), std::move(brickData));
    return out;
}

namespace {

// The columns of window r of an SBR, all of z.
Expected<Sbr> cropSbr(const Sbr& sbr, const Rect& r) {
    std::vector<uint64_t> starts{0};
    std::vector<uint32_t> attrs, tops;
    const uint32_t w = sbr.dims().w;
    for (uint32_t y = r.y0; y < r.y0 + r.h; ++y)
        for (uint32_t x = r.x0; x < r.x0 + r.w; ++x) {
            const uint64_t c = uint64_t(y) * w + x;
            const auto a = sbr.attrs(c);
            const auto t = sbr.tops(c);
            attrs.insert(attrs.end(), a.begin(), a.end());
            tops.insert(tops.end(), t.begin(), t.end());
            starts.push_back(attrs.size());
        }
    VolumeDesc desc = sbr.desc();
    desc.dims = {r.w, r.h, sbr.dims().d};
    return Sbr::fromArrays(desc, std::move(starts), std::move(attrs), std::move(tops), true);
}

// The QuadStack of one brick leaf at the root (its pieces as addBrickLeaves lays them out).
QuadStack rootLeaf(const Sbr& sbr, const std::vector<uint32_t>& palette, Kept& leaf) {
    const uint32_t d = sbr.dims().d;
    std::vector<layout::Interval> intervals;
    uint32_t brick = 0;
    for (size_t p = 0; p < leaf.pieces.size(); ++p) {
        const uint32_t top = p + 1 == leaf.pieces.size() ? d : leaf.pieces[p].z1;
        const uint32_t attr = leaf.pieces[p].value == UINT32_MAX ? layout::kBrickAttr + brick++ : leaf.pieces[p].value;
        intervals.push_back({attr, layout::kInlineTop | top});
    }
    std::vector<layout::Node> nodes{{0, 0}, {0, uint32_t(intervals.size())}};
    std::vector<layout::BrickRecord> bricks;
    std::vector<uint8_t> data;
    for (size_t b = 0; b < leaf.recs.size(); ++b) {
        leaf.recs[b].offset = data.size();
        bricks.push_back(leaf.recs[b]);
        data.insert(data.end(), leaf.payloads[b].begin(), leaf.payloads[b].end());
        std::vector<uint8_t>().swap(leaf.payloads[b]);
    }
    bricks.push_back({0, 0, data.size()});
    QuadStack out = QuadStack::fromArrays(sbr.desc(), std::move(nodes), std::move(intervals),
                                          {layout::HeightfieldRecord{0, 0, 0, 0, 0, 0}}, {}, palette);
    out.setBricks(std::move(bricks), std::move(data));
    return out;
}

}  // namespace

Expected<std::optional<QuadStack>> brickRootIfNotLayered(const Sbr& sbr, const std::vector<uint32_t>& palette,
                                                         uint64_t distinctSequences, const BuildOptions& options) {
    const unsigned threads = options.threads;
    const Dims d = sbr.dims();
    const uint64_t columns = d.columns();
    if (palette.empty() || columns < kTrialMinColumns || double(distinctSequences) < kTrialDistinctShare * double(columns))
        return std::optional<QuadStack>();
    // Four windows, one in the middle of each quadrant of the plane, each built both ways.
    // Each window's best leaf is also priced in every brick layout alone: the layouts
    // within kTrialLayoutMargin of the smallest over the four windows are the only ones the
    // volume's leaf is encoded in (on the battery the column runs: the block codes, twice
    // their size there, are not encoded over the whole volume).
    const uint32_t ww = std::min(kTrialWindow, d.w / 2), wh = std::min(kTrialWindow, d.h / 2);
    // The windows are tried a thread each.
    uint64_t windowCost[4][bk::kLayoutCount] = {};
    std::array<Status, 4> errors;
    std::array<bool, 4> bricksWin{};
    const unsigned outer = std::min(4u, detail::resolveThreads(threads));
    const unsigned inner = std::max(1u, detail::resolveThreads(threads) / outer);
    detail::parallelFor(4, outer, [&](uint64_t q) {
        errors[q] = [&]() -> Status {
            const Rect r{uint32_t(q & 1) * (d.w / 2) + (d.w / 2 - ww) / 2, uint32_t(q >> 1) * (d.h / 2) + (d.h / 2 - wh) / 2,
                         ww, wh};
            QS_ASSIGN_OR_RETURN(Sbr window, cropSbr(sbr, r));
            BuildOptions stacksOnly = options;  // the caller's codecs and matching
            stacksOnly.brickLeaves = false;
            stacksOnly.threads = inner;
            QS_ASSIGN_OR_RETURN(QuadStack stacks, buildQuadStack(window, stacksOnly));
            const IndexColumns cols(window, palette, inner);
            Kept leaf;
            uint64_t brickCost = 0;
            QS_RETURN_IF_ERROR(bestLeaf(cols, sbr.type(), inner, {0, 0, ww, wh}, 0, d.d, leaf, brickCost));
            if (double(brickCost) * kTrialMargin > double(stacks.coreBytes())) return Status::ok();
            bricksWin[q] = true;
            // The leaf in each layout alone: the sizes its encoding in every layout found.
            for (uint32_t l = 0; l < bk::kLayoutCount; ++l) {
                uint64_t& c = windowCost[q][l];
                c = sizeof(layout::Node) + sizeof(layout::Interval) * leaf.pieces.size();
                for (const auto& sizes : leaf.layoutBytes) c += sizeof(layout::BrickRecord) + sizes[l];
            }
            return Status::ok();
        }();
    });
    for (uint32_t q = 0; q < 4; ++q) QS_RETURN_IF_ERROR(errors[q]);
    for (uint32_t q = 0; q < 4; ++q)
        if (!bricksWin[q]) return std::optional<QuadStack>();
    uint64_t layoutCost[bk::kLayoutCount] = {};
    for (uint32_t q = 0; q < 4; ++q)
        for (uint32_t l = 0; l < bk::kLayoutCount; ++l) layoutCost[l] += windowCost[q][l];
    const uint64_t cheapest = *std::min_element(std::begin(layoutCost), std::end(layoutCost));
    uint32_t layouts = 0;
    for (uint32_t l = 0; l < bk::kLayoutCount; ++l)
        if (double(layoutCost[l]) <= kTrialLayoutMargin * double(cheapest)) layouts |= 1u << l;
    // Column runs alone are read from the runs: no expanded indices.
    const IndexColumns cols(sbr, palette, threads, layouts != 1u << uint32_t(bk::PayloadLayout::kColumnRuns));
    Kept leaf;
    uint64_t cost = 0;
    QS_RETURN_IF_ERROR(bestLeaf(cols, sbr.type(), threads, {0, 0, d.w, d.h}, 0, d.d, leaf, cost, layouts));
    if (leaf.recs.size() > layout::kMaxBricks) return std::optional<QuadStack>();
    return std::optional<QuadStack>(rootLeaf(sbr, palette, leaf));
}

void addStructureStats(const QuadStack& q, BuildStats& st) {
    const BuildStats s = summarize(q);
    st.nodes = s.nodes, st.leaves = s.leaves, st.emptyNodes = s.emptyNodes, st.depth = s.depth;
    st.intervals = s.intervals, st.terminalIntervals = s.terminalIntervals, st.wildcardIntervals = s.wildcardIntervals;
    st.heightfields = s.heightfields, st.inlineTops = s.inlineTops;
    st.heightfieldSamples = s.heightfieldSamples, st.rawHeightfieldBytes = s.rawHeightfieldBytes;
    st.bricks = s.bricks, st.brickVoxels = s.brickVoxels;
    std::copy(std::begin(s.brickLayoutCount), std::end(s.brickLayoutCount), st.brickLayoutCount);
    st.treeBytes = s.treeBytes, st.gstackBytes = s.gstackBytes, st.heightfieldDirBytes = s.heightfieldDirBytes;
    st.heightfieldDataBytes = s.heightfieldDataBytes, st.paletteBytes = s.paletteBytes;
    st.brickDirBytes = s.brickDirBytes, st.brickDataBytes = s.brickDataBytes, st.totalBytes = s.totalBytes;
    std::fill(std::begin(st.codecCount), std::end(st.codecCount), 0);
    std::fill(std::begin(st.blockSizeCount), std::end(st.blockSizeCount), 0);
    const auto& recs = q.sections().heightfields;
    for (size_t i = 0; i + 1 < recs.size(); ++i) {
        ++st.codecCount[codecSlot(recs[i].codec)];
        if (recs[i].codec == uint8_t(layout::HfCodec::kBlock)) ++st.blockSizeCount[recs[i].param];
    }
}

}  // namespace qs::build_detail
