// QuadStack — the records of the tree, gstack table and heightfield directory.
//
// These plain structs are at once the in-memory representation used by every query,
// the bytes of the corresponding file sections (format-spec/quadstack-format.md §5–§7)
// and the std430 layout of the GPU buffers: the file is the memory layout. Every field
// is little-endian and carries its offset and size; static_asserts guard the layout
// and tests/format/test_spec.cpp checks every offsetof against the spec.
//
//   tree section        gstack table           heightfield directory     heightfield data
//   +------------+      +-----------------+    +-------------------+     +--------------+
//   | Node 0     |----->| Interval        |--->| HeightfieldRecord |---->| payload 0    |
//   | Node 1     |  ,-->| Interval        |    | HeightfieldRecord |--,  | payload 1    |
//   | ...        |  |   | ...             |    | ...               |  '->| ...          |
//   | sentinel   |--'   +-----------------+    | sentinel          |     +--------------+
//   +------------+                             +-------------------+
//
// Quadtree geometry is implicit: node 0 covers the whole w × h plane; a node whose
// rectangle is (x0, y0, w, h) with firstChild != 0 has its children at firstChild,
// firstChild + 1, ... in the order (low x, low y), (high x, low y), (low x, high y),
// (high x, high y), where an axis of length 1 is not split (so 2 or 4 children) and a
// split axis of length n gives the low half ceil(n / 2) and the high half floor(n / 2).
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace qs::layout {

inline constexpr uint32_t kWildcard = 0xFFFFFFFFu;  // Interval::attr of a *-interval
inline constexpr uint32_t kInlineTop = 0x80000000u;  // Interval::top flag: inline height
inline constexpr uint32_t kMaxInlineHeight = 0x7FFFFFFFu;
inline constexpr uint32_t kMaxDepth = 64;  // a reader rejects deeper trees
// Interval::attr of a brick interval (format 1.1, feature Brick_Intervals): kBrickAttr +
// the index of its BrickRecord, below kWildcard.
inline constexpr uint32_t kBrickAttr = 0x80000000u;
inline constexpr uint32_t kMaxBricks = 0x7FFFFFFFu;
inline constexpr bool isBrickAttr(uint32_t attr) { return attr >= kBrickAttr && attr != kWildcard; }

// One quadtree node. The tree section holds numNodes + 1 records; the last one is a
// sentinel whose firstInterval is the number of intervals (and firstChild is 0).
struct Node {
    uint32_t firstChild;     // offset 0, size 4: index of the first child, 0 for a leaf
    uint32_t firstInterval;  // offset 4, size 4: first interval of this node's gstack;
                             // the gstack is [firstInterval, next node's firstInterval)
};
static_assert(sizeof(Node) == 8 && offsetof(Node, firstInterval) == 4);

// One interval of a (partial) gstack. Within a node, intervals are ordered bottom-up
// and at every column their tops are non-decreasing (zero thickness is allowed).
struct Interval {
    uint32_t attr;  // offset 0, size 4: index into the palette, or kWildcard
    uint32_t top;   // offset 4, size 4: kInlineTop | h for a top constant at h over the
                    // node, else an index into the heightfield directory
};
static_assert(sizeof(Interval) == 8 && offsetof(Interval, top) == 4);

// Heightfield codec identifiers (format-spec §7.1). Values are normative.
enum class HfCodec : uint8_t {
    kConstant = 1,  // every sample equals `base`; no payload
    kRaw16 = 2,     // sample = base + u16[ly * w + lx]
    kRaw32 = 3,     // sample = u32[ly * w + lx]
    kBlock = 4,     // block codec (libqs/include/qs/codec.h)
    kRice = 5,      // Rice codec, format 1.1 (feature Codec_5; qs/detail/rice_codec.h)
};
// Counters indexed by codec id (BuildStats::codecCount, SizeBreakdown::codecCount) have
// this many slots: ids 1 .. kHfCodecSlots - 1, and slot 0 for an id that no codec of
// this library knows (qs::codecSlot()).
inline constexpr uint32_t kHfCodecSlots = 6;

// One heightfield. Its domain is the rectangle of the node at depth `depth` on the
// path from the root to any node that references it (the owning node). The directory
// holds numHeightfields + 1 records; the sentinel's offset is the data section size.
struct HeightfieldRecord {
    uint8_t codec;    // offset 0, size 1: HfCodec
    uint8_t depth;    // offset 1, size 1: depth of the owning node (root = 0)
    uint8_t param;    // offset 2, size 1: codec parameter (block: log2 of block size)
    uint8_t flags;    // offset 3, size 1: reserved, must be 0
    uint32_t base;    // offset 4, size 4: codec-specific base value
    uint64_t offset;  // offset 8, size 8: payload offset in the heightfield data section,
                      // a multiple of 4; payload size = next record's offset - offset
};
static_assert(sizeof(HeightfieldRecord) == 16 && offsetof(HeightfieldRecord, offset) == 8);

// One brick (format 1.1, feature Brick_Intervals; spec §15.3): the voxels of a brick
// interval, block-coded (format-spec/codec-brick.md) over the rectangle of the node
// whose interval names it × [z0, z0 + depth); its values are palette indices. The brick
// directory (BDIR) holds numBricks + 1 records; the sentinel's offset is the size of the
// brick data (BDAT).
struct BrickRecord {
    uint32_t z0;      // offset 0, size 4: first z of the brick
    uint32_t depth;   // offset 4, size 4: extent along z, >= 1, z0 + depth <= Depth
    uint64_t offset;  // offset 8, size 8: payload offset in BDAT, a multiple of 8;
                      // payload size = next record's offset - offset
};
static_assert(sizeof(BrickRecord) == 16 && offsetof(BrickRecord, offset) == 8);

// Axis-aligned rectangle of columns [x0, x0 + w) × [y0, y0 + h). A trivial aggregate
// (like the records above): `Rect r{}` is zero, `Rect r;` is uninitialised, which keeps
// the per-query path arrays free.
struct Rect {
    uint32_t x0, y0, w, h;
    uint64_t area() const { return uint64_t(w) * h; }
    bool contains(uint32_t x, uint32_t y) const { return x - x0 < w && y - y0 < h; }
    bool operator==(const Rect&) const = default;
};
static_assert(std::is_trivial_v<Rect>);

// Number of children of a node with rectangle r that is split (2 or 4; 0 for 1×1).
inline constexpr uint32_t childCount(const Rect& r) {
    const uint32_t n = (r.w > 1 ? 2u : 1u) * (r.h > 1 ? 2u : 1u);
    return n == 1 ? 0u : n;
}

// Rectangle of child `i` (0 <= i < childCount(r)).
inline constexpr Rect childRect(const Rect& r, uint32_t i) {
    // ceil(n / 2) in 64 bits: n + 1 overflows 32 bits at n = 2^32 - 1 (spec §8.1).
    const uint32_t wl = r.w > 1 ? uint32_t((uint64_t(r.w) + 1) / 2) : r.w;
    const uint32_t hl = r.h > 1 ? uint32_t((uint64_t(r.h) + 1) / 2) : r.h;
    const uint32_t nx = r.w > 1 ? 2 : 1;
    const uint32_t ix = i % nx, iy = i / nx;
    Rect c{};
    c.x0 = r.x0 + (ix ? wl : 0);
    c.w = ix ? r.w - wl : wl;
    c.y0 = r.y0 + (iy ? hl : 0);
    c.h = iy ? r.h - hl : hl;
    return c;
}

// Index (0..childCount-1) of the child of r that contains column (x, y).
inline constexpr uint32_t childIndexOf(const Rect& r, uint32_t x, uint32_t y) {
    const uint32_t nx = r.w > 1 ? 2 : 1;
    const uint32_t ix = r.w > 1 && x - r.x0 >= (uint64_t(r.w) + 1) / 2 ? 1 : 0;
    const uint32_t iy = r.h > 1 && y - r.y0 >= (uint64_t(r.h) + 1) / 2 ? 1 : 0;
    return iy * nx + ix;
}

}  // namespace qs::layout
