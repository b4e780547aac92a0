// QuadStack queries (paper §6.1): point sample (Alg. 2, with binary search over the
// interval tops instead of a linear scan), column ("virtual borehole"), box decode.
//
// All queries walk the tree from the root keeping the rectangle of every node on the
// path (path[depth]); a heightfield record names the depth of its owning node, whose
// rectangle is its domain.
#include <algorithm>
#include <atomic>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>

#include "qs/detail/brick_codec.h"
#include "qs/detail/interval_search.h"
#include "qs/detail/parallel.h"
#include "qs/inspect.h"
#include "qs/mipmap.h"
#include "qs/quadstack.h"
#include "qs/stream.h"

namespace qs {

using layout::Rect;

QuadStack QuadStack::fromArrays(const VolumeDesc& desc, std::vector<layout::Node> nodes,
                                std::vector<layout::Interval> intervals,
                                std::vector<layout::HeightfieldRecord> heightfields,
                                std::vector<uint8_t> heightfieldData, std::vector<uint32_t> palette) {
    struct Storage {
        std::vector<layout::Node> nodes;
        std::vector<layout::Interval> intervals;
        std::vector<layout::HeightfieldRecord> heightfields;
        std::vector<uint8_t> data;
        std::vector<uint32_t> palette;
    };
    auto s = std::make_shared<Storage>();
    s->nodes = std::move(nodes);
    s->intervals = std::move(intervals);
    s->heightfields = std::move(heightfields);
    s->data = std::move(heightfieldData);
    s->palette = std::move(palette);
    QuadStackSections sec{s->nodes, s->intervals, s->heightfields, s->data, s->palette};
    return fromSections(desc, sec, std::move(s));
}

QuadStack QuadStack::fromSections(const VolumeDesc& desc, const QuadStackSections& sections,
                                  std::shared_ptr<const void> backing) {
    QuadStack q;
    q.mDesc = desc;
    q.mSections = sections;
    q.mBacking = std::move(backing);
    q.mHeightBounds = std::make_shared<HeightBounds>();
    return q;
}

struct QuadStack::HeightBounds {
    std::once_flag once;
    std::atomic<bool> ready{false};  // set once built: the queries' fast path skips call_once
    std::vector<uint32_t> words;  // kBoundWords per record (computeHeightBounds)
    std::vector<uint32_t> tiles;  // the texels of the records decoded to find their bounds
};

namespace {

// Per heightfield record (QuadStack::heightBounds()), kBoundWords words:
//   0, 1  the least and greatest height over its domain: from the 1 × 1 level of the MIPS
//         section where there is one (O(records)), else by decoding the record once over
//         its domain (O(samples)); a record that no interval references keeps [0, 2^32 − 1],
//         which decides nothing;
//   2..5  texels of min–max bounds over square footprints of its domain, where it is
//         larger than one: its finest MIPS level where the section has one for it, else
//         16 × 16 tiles made while decoding it (kept in HeightBounds::tiles): the word where
//         the texels start, the texels per row (0: none), the values' base, and the
//         footprint's log2 | value bytes << 8 | 1 << 16 for tiles of this index. Their
//         bounds decide most of the comparisons that the whole-field bounds leave (on the
//         terrains nine in ten) with one read where a sample of the block codec takes three
//         or four dependent ones.
constexpr uint32_t kTileLog2 = 4;
constexpr uint32_t kOwnedTiles = 1u << 16;

void computeHeightBounds(const QuadStack& q, std::vector<uint32_t>& mm, std::vector<uint32_t>& tiles) {
    const QuadStackSections& s = q.sections();
    const uint64_t records = q.heightfieldCount();  // the directory's records, without its sentinel
    const std::vector<Rect> domains = heightfieldDomains(q);
    std::optional<MipmapView> mips;
    if (!s.mipmaps.empty())
        if (auto view = MipmapView::open(q)) mips = std::move(*view);
    mm.assign(QuadStack::kBoundWords * records, 0);
    tiles.clear();
    std::vector<uint32_t> heights;
    for (uint64_t r = 0; r < records; ++r) {
        const layout::HeightfieldRecord& rec = s.heightfields[r];
        const Rect& d = domains[r];
        uint32_t* w = mm.data() + QuadStack::kBoundWords * r;
        MinMax b{0, UINT32_MAX};
        if (rec.codec == uint8_t(layout::HfCodec::kConstant)) {
            b = {rec.base, rec.base};
        } else if (d.w == 0) {
            // unreferenced
        } else if (mips && mips->levelCount(uint32_t(r))) {
            b = mips->texel(uint32_t(r), mips->levelCount(uint32_t(r)) - 1, 0, 0);
            if (mips->levelCount(uint32_t(r)) > 1) {
                const MipmapView::Level level = mips->level(uint32_t(r), 0);
                w[2] = uint32_t(mips->levelWord(uint32_t(r), 0));
                w[3] = level.width;
                w[4] = mips->valueBase(uint32_t(r));
                w[5] = level.log2Footprint | mips->valueBytes(uint32_t(r)) << 8;
            }
        } else if (const CodecInfo* codec = findCodec(rec.codec)) {
            heights.resize(size_t(d.area()));
            codec->decodeRect(rec, s.heightfieldData.data() + rec.offset, d.w, d.h, {0, 0, d.w, d.h}, heights.data());
            const auto [lo, hi] = std::minmax_element(heights.begin(), heights.end());
            b = {*lo, *hi};
            if (std::max(d.w, d.h) > (1u << kTileLog2)) {
                // 16 × 16 tiles, values above the field's least height: two 16-bit values in
                // a word where the range allows, else two words.
                const uint32_t tx = (d.w + (1u << kTileLog2) - 1) >> kTileLog2;
                const uint32_t ty = (d.h + (1u << kTileLog2) - 1) >> kTileLog2;
                const uint32_t valueBytes = b.max - b.min < 0xFFFFu ? 2 : 4;
                const size_t at = tiles.size();
                tiles.resize(at + size_t(tx) * ty * (valueBytes / 2), 0);
                for (uint32_t j = 0; j < ty; ++j)
                    for (uint32_t i = 0; i < tx; ++i) {
                        uint32_t tmin = UINT32_MAX, tmax = 0;
                        for (uint32_t y = j << kTileLog2; y < std::min(d.h, (j + 1) << kTileLog2); ++y)
                            for (uint32_t x = i << kTileLog2; x < std::min(d.w, (i + 1) << kTileLog2); ++x) {
                                const uint32_t v = heights[size_t(y) * d.w + x];
                                tmin = std::min(tmin, v);
                                tmax = std::max(tmax, v);
                            }
                        const uint64_t t = uint64_t(j) * tx + i;
                        if (valueBytes == 2) {
                            tiles[at + t] = (tmin - b.min) | (tmax - b.min) << 16;
                        } else {
                            tiles[at + 2 * t] = tmin - b.min;
                            tiles[at + 2 * t + 1] = tmax - b.min;
                        }
                    }
                w[2] = uint32_t(at);
                w[3] = tx;
                w[4] = b.min;
                w[5] = kTileLog2 | valueBytes << 8 | kOwnedTiles;
            }
        }
        w[0] = b.min;
        w[1] = b.max;
    }
}

}  // namespace

const QuadStack::HeightBounds* QuadStack::heightBounds() const {
    if (!mHeightBounds) return nullptr;
    if (!mHeightBounds->ready.load(std::memory_order_acquire))
        std::call_once(mHeightBounds->once, [this] {
            computeHeightBounds(*this, mHeightBounds->words, mHeightBounds->tiles);
            mHeightBounds->ready.store(true, std::memory_order_release);
        });
    return mHeightBounds.get();
}

uint64_t QuadStack::queryIndexBytes() const {
    const HeightBounds* b = heightBounds();
    return b ? 4 * (b->words.size() + b->tiles.size()) : 0;
}

void QuadStack::setMipmaps(std::vector<uint8_t> bytes) {
    if (bytes.empty()) {
        mOwnedMipmaps.reset();
        mSections.mipmaps = {};
        mHeightBounds = std::make_shared<HeightBounds>();
        return;
    }
    mOwnedMipmaps = std::make_shared<const std::vector<uint8_t>>(std::move(bytes));
    mSections.mipmaps = *mOwnedMipmaps;
    mHeightBounds = std::make_shared<HeightBounds>();  // the texel hints point into the section
}

void QuadStack::setBricks(std::vector<layout::BrickRecord> records, std::vector<uint8_t> data) {
    if (records.empty()) {
        mOwnedBricks.reset();
        mSections.bricks = {};
        mSections.brickData = {};
        return;
    }
    struct Storage {
        std::vector<layout::BrickRecord> records;
        std::vector<uint8_t> data;
    };
    auto s = std::make_shared<Storage>(Storage{std::move(records), std::move(data)});
    mSections.bricks = s->records;
    mSections.brickData = s->data;
    mOwnedBricks = std::move(s);
}

uint64_t QuadStack::coreBytes() const {
    return mSections.nodes.size_bytes() + mSections.intervals.size_bytes() + mSections.heightfields.size_bytes() +
           mSections.heightfieldData.size_bytes() + mSections.palette.size_bytes() + mSections.bricks.size_bytes() +
           mSections.brickData.size_bytes();
}

namespace {

// The brick of a brick interval over a node rectangle (validateStructure checked the
// index and the payload for this rectangle).
detail::brick::BrickView brickOf(const QuadStackSections& s, AttrType type, uint32_t attr, const Rect& rect,
                                 uint32_t& z0) {
    const layout::BrickRecord& rec = s.bricks[attr - layout::kBrickAttr];
    z0 = rec.z0;
    return detail::brick::BrickView(s.brickData.data() + rec.offset, {rect.w, rect.h, rec.depth}, type);
}

}  // namespace

uint32_t QuadStack::brickValue(uint32_t attr, const Rect& rect, uint32_t x, uint32_t y, uint32_t z) const {
    uint32_t z0 = 0;
    const detail::brick::BrickView b = brickOf(mSections, mDesc.type, attr, rect, z0);
    const uint32_t fill = mDesc.nodata.value_or(0);
    if (z - z0 >= b.dims().d) return fill;  // outside the brick: only in a file that fails §10
    const uint32_t i = b.sample(x - rect.x0, y - rect.y0, z - z0);
    return i < mSections.palette.size() ? mSections.palette[i] : fill;
}

void QuadStack::appendBrickRuns(uint32_t attr, const Rect& rect, uint32_t x, uint32_t y, uint32_t z0, uint32_t z1,
                                std::vector<ColumnRun>& out) const {
    uint32_t bz = 0;
    const detail::brick::BrickView b = brickOf(mSections, mDesc.type, attr, rect, bz);
    const uint32_t fill = mDesc.nodata.value_or(0);
    auto append = [&](uint32_t value, uint32_t bottom, uint32_t top) {
        if (!out.empty() && out.back().value == value && out.back().top == bottom)
            out.back().top = top;
        else
            out.push_back({value, bottom, top});
    };
    // Inside the brick its runs; outside it (only in a file that fails §10) the fill.
    const uint32_t in0 = std::clamp(z0, bz, bz + b.dims().d), in1 = std::clamp(z1, bz, bz + b.dims().d);
    if (z0 < std::min(in0, z1)) append(fill, z0, std::min(in0, z1));
    if (in0 < in1) {
        thread_local std::vector<detail::brick::Run> runs;
        b.columnRuns(x - rect.x0, y - rect.y0, in0 - bz, in1 - bz, runs);
        uint32_t bottom = in0;
        for (const auto& r : runs) {
            const uint32_t top = bz + r.lastZ + 1;
            append(r.value < mSections.palette.size() ? mSections.palette[r.value] : fill, bottom, top);
            bottom = top;
        }
    }
    if (std::max(in1, z0) < z1) append(fill, std::max(in1, z0), z1);
}

inline uint32_t QuadStack::topAt(uint32_t interval, const Rect* path, uint32_t x, uint32_t y) const {
    const uint32_t t = mSections.intervals[interval].top;
    if (t & layout::kInlineTop) return t & layout::kMaxInlineHeight;
    const layout::HeightfieldRecord& rec = mSections.heightfields[t];
    const Rect& r = path[rec.depth];
    return heightfieldSample(rec, mSections.heightfieldData.data() + rec.offset, r.w, x - r.x0, y - r.y0);
}

inline bool QuadStack::topAbove(uint32_t interval, const Rect* path, uint32_t x, uint32_t y, uint32_t z,
                                const HeightBounds* bounds) const {
    const uint32_t t = mSections.intervals[interval].top;
    if (t & layout::kInlineTop) return (t & layout::kMaxInlineHeight) > z;
    if (bounds) {
        const uint32_t* b = bounds->words.data() + kBoundWords * uint64_t(t);
        if (z < b[0]) return true;
        if (z >= b[1]) return false;
        if (b[3]) {
            // The texel over (x, y) of the finest MIPS level, or the tile: its bounds, where they decide.
            const Rect& r = path[mSections.heightfields[t].depth];
            const uint32_t shift = b[5] & 0xFFu, valueBytes = (b[5] >> 8) & 0xFFu;
            const uint64_t i = uint64_t((y - r.y0) >> shift) * b[3] + ((x - r.x0) >> shift);
            const uint8_t* texels =
                b[5] & kOwnedTiles ? reinterpret_cast<const uint8_t*>(bounds->tiles.data()) : mSections.mipmaps.data();
            const MinMax m = mipmapTexel(texels, b[2], i, valueBytes);
            if (z < m.min + b[4]) return true;
            if (z >= m.max + b[4]) return false;
        }
    }
    return topAt(interval, path, x, y) > z;
}

uint32_t QuadStack::sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const {
    Rect path[layout::kMaxDepth];
    path[0] = {0, 0, mDesc.dims.w, mDesc.dims.h};
    const layout::Node* nodes = mSections.nodes.data();
    const layout::Interval* iv = mSections.intervals.data();
    const HeightBounds* bounds = heightBounds();
    uint32_t node = 0;
    for (uint32_t depth = 0;; ++depth) {
        const uint32_t b = nodes[node].firstInterval, e = nodes[node + 1].firstInterval;
        const uint32_t lo =
            detail::firstIntervalAbove(b, e, [&](uint32_t i) { return topAbove(i, path, x, y, z, bounds); });
        if (lo < e && iv[lo].attr != layout::kWildcard)
            return layout::isBrickAttr(iv[lo].attr) ? brickValue(iv[lo].attr, path[depth], x, y, z)
                                                    : mSections.palette[iv[lo].attr];
        const uint32_t child = nodes[node].firstChild;
        if (child == 0 || depth + 1 >= layout::kMaxDepth) return mDesc.nodata.value_or(0);  // invalid file
        const uint32_t ci = layout::childIndexOf(path[depth], x, y);
        path[depth + 1] = layout::childRect(path[depth], ci);
        node = child + ci;
    }
}

Expected<uint32_t> QuadStack::sample(uint32_t x, uint32_t y, uint32_t z) const {
    const Dims& d = mDesc.dims;
    if (x >= d.w || y >= d.h || z >= d.d)
        return Status(ErrorCode::kOutOfRange, "voxel (" + std::to_string(x) + ", " + std::to_string(y) + ", " +
                                                  std::to_string(z) + ") is outside the volume " +
                                                  std::to_string(d.w) + "x" + std::to_string(d.h) + "x" +
                                                  std::to_string(d.d));
    return sampleUnchecked(x, y, z);
}

void QuadStack::columnVisit(uint32_t node, uint32_t depth, Rect* path, uint32_t x, uint32_t y, uint32_t lo,
                            uint32_t hi, std::vector<ColumnRun>& out) const {
    const layout::Node* nodes = mSections.nodes.data();
    const layout::Interval* iv = mSections.intervals.data();
    const uint32_t b = nodes[node].firstInterval, e = nodes[node + 1].firstInterval;
    const uint32_t child = nodes[node].firstChild;
    if (b == e) {  // no gstack here: everything is below
        if (child == 0 || depth + 1 >= layout::kMaxDepth) return;
        const uint32_t ci = layout::childIndexOf(path[depth], x, y);
        path[depth + 1] = layout::childRect(path[depth], ci);
        columnVisit(child + ci, depth + 1, path, x, y, lo, hi, out);
        return;
    }
    const HeightBounds* bounds = heightBounds();
    const uint32_t first =
        detail::firstIntervalAbove(b, e, [&](uint32_t i) { return topAbove(i, path, x, y, lo, bounds); });
    uint32_t bottom = lo;
    for (uint32_t i = first; i < e && bottom < hi; ++i) {
        const uint32_t top = std::min(topAt(i, path, x, y), hi);
        if (top <= bottom) continue;  // zero thickness here (or out of order: skipped)
        if (layout::isBrickAttr(iv[i].attr)) {
            appendBrickRuns(iv[i].attr, path[depth], x, y, bottom, top, out);
        } else if (iv[i].attr != layout::kWildcard) {
            const uint32_t value = mSections.palette[iv[i].attr];
            if (!out.empty() && out.back().value == value && out.back().top == bottom)
                out.back().top = top;
            else
                out.push_back({value, bottom, top});
        } else if (child != 0 && depth + 1 < layout::kMaxDepth) {
            const uint32_t ci = layout::childIndexOf(path[depth], x, y);
            path[depth + 1] = layout::childRect(path[depth], ci);
            columnVisit(child + ci, depth + 1, path, x, y, bottom, top, out);
        }
        bottom = top;
    }
}

void QuadStack::columnRange(uint32_t x, uint32_t y, uint32_t z0, uint32_t z1, std::vector<ColumnRun>& out) const {
    out.clear();
    Rect path[layout::kMaxDepth];
    path[0] = {0, 0, mDesc.dims.w, mDesc.dims.h};
    columnVisit(0, 0, path, x, y, z0, z1, out);
}

Status QuadStack::column(uint32_t x, uint32_t y, std::vector<ColumnRun>& out) const {
    if (x >= mDesc.dims.w || y >= mDesc.dims.h)
        return {ErrorCode::kOutOfRange, "column (" + std::to_string(x) + ", " + std::to_string(y) +
                                            ") is outside the volume " + std::to_string(mDesc.dims.w) + "x" +
                                            std::to_string(mDesc.dims.h)};
    columnRange(x, y, 0, mDesc.dims.d, out);
    return Status::ok();
}

// The tile decoder of stream.cpp: per xy tile, heightfields decoded over the tile and
// the runs written plane by plane (sequential stores).
Status QuadStack::decodeBoxInto(const Box& box, void* out, size_t outBytes, unsigned threads) const {
    return decodeBoxTiled(*this, box, out, outBytes, threads);
}

Expected<Volume> QuadStack::decodeBox(const Box& box, unsigned threads) const {
    return decodeChecked(*this, box, kDefaultDecodeLimitBytes, threads);
}

Expected<Volume> QuadStack::decode(unsigned threads) const {
    return decodeBox({0, 0, 0, mDesc.dims.w, mDesc.dims.h, mDesc.dims.d}, threads);
}

std::vector<Rect> QuadStack::nodeRects() const {
    std::vector<Rect> rects(nodeCount());
    if (rects.empty()) return rects;
    rects[0] = {0, 0, mDesc.dims.w, mDesc.dims.h};
    for (uint64_t i = 0; i < rects.size(); ++i) {
        const uint32_t c = mSections.nodes[i].firstChild;
        if (!c) continue;
        const uint32_t n = layout::childCount(rects[i]);
        for (uint32_t k = 0; k < n && c + k < rects.size(); ++k) rects[c + k] = layout::childRect(rects[i], k);
    }
    return rects;
}

std::vector<uint32_t> QuadStack::nodeDepths() const {
    std::vector<uint32_t> depth(nodeCount(), 0);
    const auto rects = nodeRects();
    for (uint64_t i = 0; i < depth.size(); ++i) {
        const uint32_t c = mSections.nodes[i].firstChild;
        if (!c) continue;
        const uint32_t n = layout::childCount(rects[i]);
        for (uint32_t k = 0; k < n && c + k < depth.size(); ++k) depth[c + k] = depth[i] + 1;
    }
    return depth;
}

}  // namespace qs
