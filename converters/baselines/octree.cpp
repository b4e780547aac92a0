// Baseline "octree": the paper's "standard octree" (§7.2, Table 1) — a pointerless octree
// with homogeneous-node collapse and leaves of small bricks where that is smaller.
//
// The root is the cube of side 2^Root_Shift >= max(w, h, d) at the origin; voxels outside
// the volume are "don't care" (they never make a node inhomogeneous). Every node is one
// 32-bit word:
//
//   bits 31..30  tag   0: constant   payload = palette index of the node's single value
//                      1: inner      payload = index of its first child word; the 8
//                                    children are consecutive, in octant order
//                                    x + 2y + 4z (bit set = upper half)
//                      2: brick      payload = offset / 8 of a side³ brick in the brick
//                                    pool (side = the node's side: 2, 4 or 8), x fastest
//   bits 29..0   payload
//
// Children are found by index, never by pointer: the tree is a flat array of 8-word
// child blocks written in post-order (every block before its parent's), so loading is
// one validation pass and no relinking. Values are palette indices (the palette is the
// sorted distinct values); brick elements are packed in 1, 2, 4, 8, 16 or 32 bits, the
// fewest powers of two that hold a palette index (element i at bit i·bits, LSB first). A non-homogeneous node of side <= 8 becomes a brick when its brick is
// no larger than its subtree (8 words per inner node plus its descendants), decided
// bottom-up by comparing the two byte counts.
//
// Payload (after the baseline header, Kind "OCTR"):
//
//   offset size                     field
//   0      1                        Root_Shift    ceil(log2(max(w, h, d)))
//   1      1                        Elem_Bits     1, 2, 4, 8, 16 or 32 (the fewest for
//                                                 Palette_Size)
//   2      2                        Reserved      zero
//   4      4                        Root_Word     the root node
//   8      4                        Palette_Size  >= 1
//   12     4                        Reserved      zero
//   16     8                        Node_Count    words in Nodes, a multiple of 8
//   24     8                        Brick_Elems   elements in Bricks, a multiple of 8
//   32     Palette_Size × 4         Palette       strictly increasing values
//   ..     Node_Count × 4           Nodes
//   ..     Brick_Elems × Elem_Bits / 8  Bricks
//   ..     zero padding to a multiple of 8
//
// Memory = file payload.
//
// Ray casting (qs/render.h): a top-down traversal that keeps the path of cubes from the
// root; a constant node is one run piece from the ray's entry to its exit, a brick is
// walked with the voxel DDA, and after a leaf the traversal goes up to the first cube
// that still contains the ray and down again into the child it enters. Children are
// chosen by comparing the crossings of the cube's mid-planes, like every other boundary.
#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "baseline_file.h"
#include "baselines.h"
#include "qs/detail/bytes.h"
#include "qs/detail/render_kernel.h"

namespace qs::convert::detail {

namespace {

constexpr uint32_t kTagConst = 0, kTagInner = 1, kTagBrick = 2;
constexpr uint32_t kPayloadBits = 30;
constexpr uint32_t kPayloadMask = (1u << kPayloadBits) - 1;
constexpr uint32_t kMaxBrickShift = 3;  // bricks of side 2, 4, 8
constexpr uint32_t kOutside = UINT32_MAX;

inline uint32_t tagOf(uint32_t w) { return w >> kPayloadBits; }
inline uint32_t payloadOf(uint32_t w) { return w & kPayloadMask; }
inline uint32_t makeWord(uint32_t tag, uint32_t payload) { return tag << kPayloadBits | payload; }

uint32_t rootShiftFor(const Dims& d) {
    const uint32_t m = std::max({d.w, d.h, d.d});
    return m <= 1 ? 0 : bitWidth(uint64_t(m) - 1);
}
uint32_t elemBitsFor(uint64_t paletteSize) {
    uint32_t bits = 1;
    while (bits < 32 && (uint64_t(1) << bits) < paletteSize) bits *= 2;
    return bits;
}

// Element i of a brick pool packed at `bits` per element.
inline uint32_t elemAt(const uint8_t* p, uint64_t i, uint32_t bits) {
    switch (bits) {
        case 32: return loadLe<uint32_t>(p + 4 * i);
        case 16: return loadLe<uint16_t>(p + 2 * i);
        case 8: return p[i];
        default: {
            const uint64_t bit = i * bits;
            return (p[bit >> 3] >> (bit & 7)) & ((1u << bits) - 1);
        }
    }
}

struct OctreeLayout {
    uint64_t palette = 32, nodes = 0, bricks = 0, total = 0;
};
OctreeLayout layoutFor(uint64_t paletteSize, uint64_t nodeCount, uint64_t brickElems, uint32_t elemBits) {
    OctreeLayout l;
    l.nodes = l.palette + 4 * paletteSize;
    l.bricks = l.nodes + 4 * nodeCount;
    l.total = (l.bricks + brickElems * elemBits / 8 + 7) & ~uint64_t(7);
    return l;
}

// Output of a (sub)tree build: post-order node words and brick elements.
struct Out {
    std::vector<uint32_t> nodes;
    std::vector<uint32_t> bricks;  // palette indices, packed when the payload is written
};

// A node result: its word (relative to its Out) or "entirely outside the volume".
struct Res {
    uint32_t word = 0;
    bool outside = false;
};

template <typename T>
class OctreeBuilder {
public:
    OctreeBuilder(const VolumeView& v, unsigned threads) : mV(v), mD(v.dims()), mThreads(threads) {}

    Status run(std::vector<uint8_t>& payload) {
        QS_RETURN_IF_ERROR(buildPalette());
        mRootShift = rootShiftFor(mD);
        Out out;
        Res root;
        const uint32_t splitShift = std::max(kMaxBrickShift, mRootShift > 3 ? mRootShift - 3 : 0);
        if (mRootShift <= splitShift) {
            root = node(out, 0, 0, 0, mRootShift);
        } else {
            // Independent subtrees of side 2^splitShift in parallel, then the levels above.
            const uint64_t n = uint64_t(1) << (mRootShift - splitShift);
            const uint64_t side = uint64_t(1) << splitShift;
            const uint64_t nx = (mD.w + side - 1) / side, ny = (mD.h + side - 1) / side, nz = (mD.d + side - 1) / side;
            mSubs.assign(n * n * n, {});
            mSubRes.assign(n * n * n, {0, true});
            mSplitShift = splitShift;
            mSubsPerAxis = n;
            qs::detail::parallelFor(nx * ny * nz, mThreads, [&](uint64_t i) {
                const uint64_t sx = i % nx, sy = (i / nx) % ny, sz = i / (nx * ny);
                const uint64_t k = (sz * n + sy) * n + sx;
                mSubRes[k] = node(mSubs[k], sx * side, sy * side, sz * side, splitShift);
            });
            for (const Out& s : mSubs)
                if (s.nodes.size() > kPayloadMask || s.bricks.size() / 8 > kPayloadMask) mOverflow = true;
            if (!mOverflow) root = upper(out, 0, 0, 0, mRootShift);
        }
        if (mOverflow || out.nodes.size() > kPayloadMask || out.bricks.size() / 8 > kPayloadMask)
            return {ErrorCode::kLimitExceeded, "octree exceeds 2^30 node words or 2^33 brick elements"};
        const uint64_t brickElems = out.bricks.size();
        const OctreeLayout l = layoutFor(mPalette.size(), out.nodes.size(), brickElems, mElemBits);
        try {
            payload.assign(size_t(l.total), 0);
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate " + std::to_string(l.total) + " bytes for the octree"};
        }
        uint8_t* p = payload.data();
        p[0] = uint8_t(mRootShift);
        p[1] = uint8_t(mElemBits);
        storeLe<uint32_t>(p + 4, root.word);
        storeLe<uint32_t>(p + 8, uint32_t(mPalette.size()));
        storeLe<uint64_t>(p + 16, out.nodes.size());
        storeLe<uint64_t>(p + 24, brickElems);
        std::memcpy(p + l.palette, mPalette.data(), 4 * mPalette.size());
        std::memcpy(p + l.nodes, out.nodes.data(), 4 * out.nodes.size());
        for (uint64_t i = 0; i < brickElems; ++i) {
            const uint32_t e = out.bricks[i];
            switch (mElemBits) {
                case 32: storeLe<uint32_t>(p + l.bricks + 4 * i, e); break;
                case 16: storeLe<uint16_t>(p + l.bricks + 2 * i, uint16_t(e)); break;
                default: {
                    const uint64_t bit = i * mElemBits;
                    p[l.bricks + (bit >> 3)] |= uint8_t(e << (bit & 7));
                }
            }
        }
        return Status::ok();
    }

private:
    // Distinct values, sorted, and the value -> index map.
    Status buildPalette() {
        const uint64_t n = mD.voxels();
        const uint64_t chunks = std::min<uint64_t>(64, (n + 4095) / 4096);
        if constexpr (sizeof(T) <= 2) {
            constexpr size_t kRange = size_t(1) << (8 * sizeof(T));
            std::vector<std::vector<uint8_t>> seen(chunks, std::vector<uint8_t>(kRange, 0));
            qs::detail::parallelFor(chunks, mThreads, [&](uint64_t c) {
                for (uint64_t i = n * c / chunks, e = n * (c + 1) / chunks; i < e; ++i) seen[c][loadLe<T>(mV.data() + i * sizeof(T))] = 1;
            });
            mLut.assign(kRange, 0);
            for (size_t v = 0; v < kRange; ++v) {
                bool any = false;
                for (const auto& s : seen) any = any || s[v];
                if (any) {
                    mLut[v] = uint32_t(mPalette.size());
                    mPalette.push_back(uint32_t(v));
                }
            }
        } else {
            std::vector<std::vector<uint32_t>> parts(chunks);
            qs::detail::parallelFor(chunks, mThreads, [&](uint64_t c) {
                std::unordered_set<uint32_t> set;
                uint32_t last = 0;
                bool haveLast = false;
                for (uint64_t i = n * c / chunks, e = n * (c + 1) / chunks; i < e; ++i) {
                    const uint32_t v = loadLe<uint32_t>(mV.data() + 4 * i);
                    if (haveLast && v == last) continue;
                    set.insert(v);
                    last = v, haveLast = true;
                }
                parts[c].assign(set.begin(), set.end());
            });
            for (const auto& p : parts) mPalette.insert(mPalette.end(), p.begin(), p.end());
            std::sort(mPalette.begin(), mPalette.end());
            mPalette.erase(std::unique(mPalette.begin(), mPalette.end()), mPalette.end());
            if (mPalette.size() > kPayloadMask)
                return {ErrorCode::kLimitExceeded, "octree palette of " + std::to_string(mPalette.size()) +
                                                       " distinct values exceeds 2^30"};
            mMap.reserve(mPalette.size());
            for (uint32_t i = 0; i < mPalette.size(); ++i) mMap.emplace(mPalette[i], i);
        }
        mElemBits = elemBitsFor(mPalette.size());
        return Status::ok();
    }

    uint32_t indexOf(T v, uint32_t& lastValue, uint32_t& lastIndex) const {
        if constexpr (sizeof(T) <= 2) {
            return mLut[v];
        } else {
            if (v != lastValue) lastValue = v, lastIndex = mMap.find(v)->second;
            return lastIndex;
        }
    }

    bool outside(uint64_t x0, uint64_t y0, uint64_t z0) const { return x0 >= mD.w || y0 >= mD.h || z0 >= mD.d; }

    // Combines eight child results: a constant when every child inside the volume holds
    // the same constant, else an inner node whose child block is appended to out.
    static Res combine(Out& out, const Res (&c)[8]) {
        int first = -1;
        bool uniform = true;
        for (int i = 0; i < 8; ++i) {
            if (c[i].outside) continue;
            if (first < 0) first = i;
            uniform = uniform && tagOf(c[i].word) == kTagConst && c[i].word == c[first].word;
        }
        if (uniform) return {c[first].word, false};
        const uint32_t base = uint32_t(out.nodes.size());
        for (const Res& r : c) out.nodes.push_back(r.outside ? makeWord(kTagConst, 0) : r.word);
        return {makeWord(kTagInner, base), false};
    }

    Res node(Out& out, uint64_t x0, uint64_t y0, uint64_t z0, uint32_t shift) {
        if (outside(x0, y0, z0)) return {0, true};
        if (shift <= kMaxBrickShift) return small(out, x0, y0, z0, shift);
        const uint32_t h = shift - 1;
        Res c[8];
        for (uint32_t o = 0; o < 8; ++o)
            c[o] = node(out, x0 + (uint64_t(o & 1) << h), y0 + (uint64_t((o >> 1) & 1) << h), z0 + (uint64_t(o >> 2) << h), h);
        return combine(out, c);
    }

    // The levels above the parallel subtrees: moves each subtree into `out` (offsetting its
    // child and brick indices) in post-order.
    Res upper(Out& out, uint64_t x0, uint64_t y0, uint64_t z0, uint32_t shift) {
        if (outside(x0, y0, z0)) return {0, true};
        if (shift == mSplitShift) {
            const uint64_t n = mSubsPerAxis;
            const uint64_t k = ((z0 >> shift) * n + (y0 >> shift)) * n + (x0 >> shift);
            return relocate(out, mSubs[k], mSubRes[k]);
        }
        const uint32_t h = shift - 1;
        Res c[8];
        for (uint32_t o = 0; o < 8; ++o)
            c[o] = upper(out, x0 + (uint64_t(o & 1) << h), y0 + (uint64_t((o >> 1) & 1) << h), z0 + (uint64_t(o >> 2) << h), h);
        return combine(out, c);
    }

    Res relocate(Out& out, Out& sub, Res r) {
        const uint64_t nodeBase = out.nodes.size();
        const uint64_t brickBase = out.bricks.size() / 8;
        if (nodeBase + sub.nodes.size() > kPayloadMask || brickBase + sub.bricks.size() / 8 > kPayloadMask) {
            mOverflow = true;
            return r;
        }
        auto move = [&](uint32_t w) {
            const uint32_t t = tagOf(w);
            if (t == kTagInner) return makeWord(t, uint32_t(payloadOf(w) + nodeBase));
            if (t == kTagBrick) return makeWord(t, uint32_t(payloadOf(w) + brickBase));
            return w;
        };
        for (uint32_t w : sub.nodes) out.nodes.push_back(move(w));
        out.bricks.insert(out.bricks.end(), sub.bricks.begin(), sub.bricks.end());
        sub = Out{};
        if (!r.outside) r.word = move(r.word);
        return r;
    }

    // A node of side <= 8: gathers its voxels as palette indices, then decides bottom-up
    // between constant, brick and subdivision by byte counts.
    Res small(Out& out, uint64_t x0, uint64_t y0, uint64_t z0, uint32_t shift) {
        const uint32_t s = 1u << shift;
        uint32_t cell[512];
        uint32_t lastValue = mPalette[0], lastIndex = 0;  // cache of the u32 value -> index map
        uint32_t firstInside = kOutside;
        bool uniform = true;
        for (uint32_t lz = 0; lz < s; ++lz)
            for (uint32_t ly = 0; ly < s; ++ly) {
                uint32_t* row = cell + (lz * s + ly) * s;
                const uint64_t z = z0 + lz, y = y0 + ly;
                if (z >= mD.d || y >= mD.h) {
                    std::fill(row, row + s, kOutside);
                    continue;
                }
                const uint8_t* src = mV.data() + ((z * mD.h + y) * mD.w) * sizeof(T);
                for (uint32_t lx = 0; lx < s; ++lx) {
                    const uint64_t x = x0 + lx;
                    if (x >= mD.w) {
                        row[lx] = kOutside;
                        continue;
                    }
                    row[lx] = indexOf(loadLe<T>(src + x * sizeof(T)), lastValue, lastIndex);
                    if (firstInside == kOutside) firstInside = row[lx];
                    uniform = uniform && row[lx] == firstInside;
                }
            }
        if (uniform) return {makeWord(kTagConst, firstInside), false};

        // Per level k (side 2^k): kind (0 uniform, 1 outside, 2 mixed), value, best cost in
        // bytes (mixed only) and whether the brick wins.
        struct Cell {
            uint8_t kind;
            bool brick;
            uint32_t value;
            uint64_t cost;
        };
        Cell level[4][512];
        for (uint32_t i = 0; i < s * s * s; ++i)
            level[0][i] = cell[i] == kOutside ? Cell{1, false, 0, 0} : Cell{0, false, cell[i], 0};
        for (uint32_t k = 1; k <= shift; ++k) {
            const uint32_t n = s >> k, m = n * 2;
            const uint64_t brickCost = (uint64_t(1) << (3 * k)) * mElemBits / 8;
            for (uint32_t lz = 0; lz < n; ++lz)
                for (uint32_t ly = 0; ly < n; ++ly)
                    for (uint32_t lx = 0; lx < n; ++lx) {
                        int first = -1;
                        bool same = true;
                        uint64_t inner = 32;
                        for (uint32_t o = 0; o < 8; ++o) {
                            const Cell& c = level[k - 1][((2 * lz + (o >> 2)) * m + 2 * ly + ((o >> 1) & 1)) * m + 2 * lx + (o & 1)];
                            inner += c.cost;
                            if (c.kind == 1) continue;
                            if (first < 0) first = int(o);
                            const Cell& f = level[k - 1][((2 * lz + (first >> 2)) * m + 2 * ly + ((first >> 1) & 1)) * m + 2 * lx + (first & 1)];
                            same = same && c.kind == 0 && c.value == f.value;
                        }
                        Cell& r = level[k][(lz * n + ly) * n + lx];
                        if (first < 0) {
                            r = {1, false, 0, 0};
                        } else if (same) {
                            const Cell& f = level[k - 1][((2 * lz + (first >> 2)) * m + 2 * ly + ((first >> 1) & 1)) * m + 2 * lx + (first & 1)];
                            r = {0, false, f.value, 0};
                        } else {
                            r = {2, brickCost <= inner, 0, std::min(brickCost, inner)};
                        }
                    }
        }
        return {emit(out, level, cell, shift, shift, 0, 0, 0), false};
    }

    template <typename Levels>
    uint32_t emit(Out& out, const Levels& level, const uint32_t* cell, uint32_t shift, uint32_t k, uint32_t lx,
                  uint32_t ly, uint32_t lz) {
        const uint32_t n = (1u << shift) >> k;
        const auto& c = level[k][(lz * n + ly) * n + lx];
        if (c.kind == 0) return makeWord(kTagConst, c.value);
        if (c.kind == 1) return makeWord(kTagConst, 0);
        if (c.brick) {
            const uint32_t s = 1u << shift, side = 1u << k;
            const uint32_t offset = uint32_t(out.bricks.size() / 8);
            for (uint32_t z = 0; z < side; ++z)
                for (uint32_t y = 0; y < side; ++y)
                    for (uint32_t x = 0; x < side; ++x) {
                        const uint32_t e = cell[((lz * side + z) * s + ly * side + y) * s + lx * side + x];
                        out.bricks.push_back(e == kOutside ? 0 : e);
                    }
            return makeWord(kTagBrick, offset);
        }
        uint32_t words[8];
        for (uint32_t o = 0; o < 8; ++o)
            words[o] = emit(out, level, cell, shift, k - 1, 2 * lx + (o & 1), 2 * ly + ((o >> 1) & 1), 2 * lz + (o >> 2));
        const uint32_t base = uint32_t(out.nodes.size());
        out.nodes.insert(out.nodes.end(), words, words + 8);
        return makeWord(kTagInner, base);
    }

    const VolumeView& mV;
    Dims mD;
    unsigned mThreads;
    uint32_t mRootShift = 0, mSplitShift = 0;
    uint64_t mSubsPerAxis = 0;
    std::vector<uint32_t> mPalette;
    uint32_t mElemBits = 1;
    std::vector<uint32_t> mLut;
    std::unordered_map<uint32_t, uint32_t> mMap;
    std::vector<Out> mSubs;
    std::vector<Res> mSubRes;
    bool mOverflow = false;
};

class OctreeRepresentation final : public PayloadRepresentation {
public:
    explicit OctreeRepresentation(const RepresentationOptions& o) : PayloadRepresentation("octree", kKindOctree, o) {}

    bool supportsRandomAccess() const override { return true; }

    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override {
        uint32_t w = mRoot, s = mRootShift;
        while (tagOf(w) == kTagInner) {
            --s;
            const uint32_t o = ((x >> s) & 1) | ((y >> s) & 1) << 1 | ((z >> s) & 1) << 2;
            w = loadLe<uint32_t>(mNodes + 4 * (uint64_t(payloadOf(w)) + o));
        }
        if (tagOf(w) == kTagConst) return loadLe<uint32_t>(mPalette + 4 * uint64_t(payloadOf(w)));
        const uint32_t m = (1u << s) - 1;
        const uint64_t e = uint64_t(payloadOf(w)) * 8 + ((((z & m) << s) | (y & m)) << s | (x & m));
        return loadLe<uint32_t>(mPalette + 4 * uint64_t(elemAt(mBricks, e, mElemBits)));
    }

    bool supportsRendering() const override { return true; }

protected:
    Status doRender(const RenderSettings& s, Image& out) const override {
        using namespace qs::detail::render;
        const uint32_t paletteSize = loadLe<uint32_t>(mPayload.data() + 8);
        std::vector<TfTexel> texels(paletteSize);
        for (uint32_t i = 0; i < paletteSize; ++i) texels[i] = makeTexel(s.tf.lookup(loadLe<uint32_t>(mPalette + 4 * uint64_t(i))));
        renderFrame(s, dims(), out, [&](const Ray& r, const RayRange& rr, const Box& clip, auto& sink) {
            cast(r, rr, clip, texels, sink);
        });
        return Status::ok();
    }

    Status doBuild(const VolumeView& v) override {
        std::vector<uint8_t> payload;
        QS_RETURN_IF_ERROR(withValueType(v.type(), [&](auto t) {
            OctreeBuilder<decltype(t)> b(v, options().threads);
            return b.run(payload);
        }));
        adopt(std::move(payload));
        return Status::ok();
    }

    Status adoptPayload(std::span<const uint8_t> payload, const VolumeDesc& desc) override {
        QS_RETURN_IF_ERROR(validate(payload, desc));
        adopt(std::vector<uint8_t>(payload.begin(), payload.end()));
        return Status::ok();
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        withValueType(desc().type, [&](auto t) {
            using T = decltype(t);
            parallelOverZ(box, options().threads, [&](uint32_t zLo, uint32_t zHi) {
                Box clip = box;
                clip.z0 = zLo, clip.z1 = zHi;
                fill<T>(mRoot, 0, 0, 0, mRootShift, clip, box, static_cast<T*>(out));
            });
        });
        return Status::ok();
    }

private:
    template <typename Sink>
    void cast(const qs::detail::render::Ray& r, const qs::detail::render::RayRange& rr, const Box& clip,
              const std::vector<qs::detail::render::TfTexel>& texels, Sink& sink) const {
        using namespace qs::detail::render;
        struct Level {
            uint32_t word;
            int64_t org[3];  // cube origin; side 2^(Root_Shift - depth)
        };
        Level lv[34];
        int k = 0;
        lv[0] = {mRoot, {0, 0, 0}};
        const int64_t c0[3] = {clip.x0, clip.y0, clip.z0}, c1[3] = {clip.x1, clip.y1, clip.z1};
        float t = rr.tIn;
        auto shiftOf = [&](int level) { return uint32_t(mRootShift) - uint32_t(level); };
        auto inside = [&](int level) {
            const int64_t side = int64_t(1) << shiftOf(level);
            for (int a = 0; a < 3; ++a)
                if (!insideAfter(r, a, lv[level].org[a], lv[level].org[a] + side, t)) return false;
            return true;
        };
        for (;;) {
            const Level& L = lv[k];
            const uint32_t shift = shiftOf(k), tag = tagOf(L.word);
            if (tag == kTagInner) {  // into the child the ray is in just after t
                const int64_t half = int64_t(1) << (shift - 1);
                Level& c = lv[k + 1];
                uint32_t o = 0;
                for (int a = 0; a < 3; ++a) {
                    const float tm = planeT(r, a, L.org[a] + half);
                    const bool high = r.pos[a] ? tm <= t : tm > t;
                    o |= uint32_t(high) << a;
                    c.org[a] = L.org[a] + (high ? half : 0);
                }
                c.word = loadLe<uint32_t>(mNodes + 4 * (uint64_t(payloadOf(L.word)) + o));
                ++k;
                continue;
            }
            const int64_t side = int64_t(1) << shift;
            float tExit = rr.tOut;
            for (int a = 0; a < 3; ++a) tExit = std::min(tExit, rangeExit(r, a, L.org[a], L.org[a] + side));
            if (tag == kTagConst) {
                const uint32_t key = payloadOf(L.word);
                if (sink.add(key, texels[key], t, tExit, [&] {
                        return voxelEntryAxis(r, slabAfter(r, 0, t), slabAfter(r, 1, t), slabAfter(r, 2, t), t);
                    }))
                    return;
            } else {
                int64_t b0[3], b1[3];
                for (int a = 0; a < 3; ++a) b0[a] = std::max(L.org[a], c0[a]), b1[a] = std::min(L.org[a] + side, c1[a]);
                const uint64_t base = uint64_t(payloadOf(L.word)) * 8;
                const bool finished = voxelDda(
                    r, b0, b1, t, tExit, sink,
                    [&](int64_t x, int64_t y, int64_t z) {
                        const uint64_t lx = uint64_t(x - L.org[0]), ly = uint64_t(y - L.org[1]), lz = uint64_t(z - L.org[2]);
                        return elemAt(mBricks, base + (((lz << shift) | ly) << shift | lx), mElemBits);
                    },
                    [&](uint32_t key) { return texels[key]; });
                if (finished) return;
            }
            t = tExit;
            if (!(t < rr.tOut)) return;
            while (k > 0 && !inside(k)) --k;
        }
    }

    // Writes the part of node `w` (cube at (x0, y0, z0), side 2^shift) inside `clip` into
    // `out`, laid out as `box`.
    template <typename T>
    void fill(uint32_t w, uint64_t x0, uint64_t y0, uint64_t z0, uint32_t shift, const Box& clip, const Box& box,
              T* out) const {
        const uint64_t side = uint64_t(1) << shift;
        const uint64_t ax = std::max<uint64_t>(x0, clip.x0), bx = std::min<uint64_t>(x0 + side, clip.x1);
        const uint64_t ay = std::max<uint64_t>(y0, clip.y0), by = std::min<uint64_t>(y0 + side, clip.y1);
        const uint64_t az = std::max<uint64_t>(z0, clip.z0), bz = std::min<uint64_t>(z0 + side, clip.z1);
        if (ax >= bx || ay >= by || az >= bz) return;
        const uint64_t bw = box.x1 - box.x0, bh = box.y1 - box.y0;
        auto at = [&](uint64_t x, uint64_t y, uint64_t z) -> T& {
            return out[((z - box.z0) * bh + (y - box.y0)) * bw + (x - box.x0)];
        };
        const uint32_t tag = tagOf(w);
        if (tag == kTagConst) {
            const T v = T(loadLe<uint32_t>(mPalette + 4 * uint64_t(payloadOf(w))));
            for (uint64_t z = az; z < bz; ++z)
                for (uint64_t y = ay; y < by; ++y) std::fill(&at(ax, y, z), &at(ax, y, z) + (bx - ax), v);
            return;
        }
        if (tag == kTagBrick) {
            const uint64_t base = uint64_t(payloadOf(w)) * 8;
            for (uint64_t z = az; z < bz; ++z)
                for (uint64_t y = ay; y < by; ++y)
                    for (uint64_t x = ax; x < bx; ++x) {
                        const uint64_t e = base + (((z - z0) << shift | (y - y0)) << shift | (x - x0));
                        at(x, y, z) = T(loadLe<uint32_t>(mPalette + 4 * uint64_t(elemAt(mBricks, e, mElemBits))));
                    }
            return;
        }
        const uint32_t h = shift - 1;
        for (uint32_t o = 0; o < 8; ++o)
            fill<T>(loadLe<uint32_t>(mNodes + 4 * (uint64_t(payloadOf(w)) + o)), x0 + (uint64_t(o & 1) << h),
                    y0 + (uint64_t((o >> 1) & 1) << h), z0 + (uint64_t(o >> 2) << h), h, clip, box, out);
    }

    static Status validate(std::span<const uint8_t> payload, const VolumeDesc& desc) {
        qs::detail::ByteReader r(payload, "OCTR payload");
        uint8_t rootShift = 0, elemBits = 0;
        uint16_t res16 = 0;
        uint32_t root = 0, paletteSize = 0, res32 = 0;
        uint64_t nodeCount = 0, brickElems = 0;
        QS_RETURN_IF_ERROR(r.u8(rootShift, "Root_Shift"));
        QS_RETURN_IF_ERROR(r.u8(elemBits, "Elem_Bits"));
        QS_RETURN_IF_ERROR(r.u16(res16, "Reserved"));
        QS_RETURN_IF_ERROR(r.u32(root, "Root_Word"));
        QS_RETURN_IF_ERROR(r.u32(paletteSize, "Palette_Size"));
        QS_RETURN_IF_ERROR(r.u32(res32, "Reserved"));
        QS_RETURN_IF_ERROR(r.u64(nodeCount, "Node_Count"));
        QS_RETURN_IF_ERROR(r.u64(brickElems, "Brick_Elems"));
        auto bad = [](const std::string& m) { return Status(ErrorCode::kCorrupt, "OCTR payload: " + m); };
        if (res16 || res32) return bad("reserved fields are not zero");
        if (rootShift != rootShiftFor(desc.dims))
            return bad("Root_Shift " + std::to_string(rootShift) + " is not " + std::to_string(rootShiftFor(desc.dims)));
        if (paletteSize == 0 || paletteSize > kPayloadMask) return bad("Palette_Size " + std::to_string(paletteSize) + " is out of range");
        if (elemBits != elemBitsFor(paletteSize))
            return bad("Elem_Bits " + std::to_string(elemBits) + " does not match Palette_Size " + std::to_string(paletteSize));
        if (nodeCount % 8 || brickElems % 8 || nodeCount > kPayloadMask + uint64_t(1) || brickElems / 8 > kPayloadMask + uint64_t(1))
            return bad("Node_Count " + std::to_string(nodeCount) + " or Brick_Elems " + std::to_string(brickElems) +
                       " is not a multiple of 8 in range");
        const OctreeLayout l = layoutFor(paletteSize, nodeCount, brickElems, elemBits);
        if (payload.size() != l.total)
            return bad("payload is " + std::to_string(payload.size()) + " bytes, expected " + std::to_string(l.total));
        const uint8_t* p = payload.data();
        for (uint32_t i = 0; i < paletteSize; ++i) {
            const uint32_t v = loadLe<uint32_t>(p + l.palette + 4 * uint64_t(i));
            if (v > attrMaxValue(desc.type) || (i && v <= loadLe<uint32_t>(p + l.palette + 4 * uint64_t(i - 1))))
                return bad("Palette[" + std::to_string(i) + "] = " + std::to_string(v) +
                           " is not increasing within the attribute type");
        }
        for (uint64_t e = 0; e < brickElems; ++e)
            if (elemAt(p + l.bricks, e, elemBits) >= paletteSize)
                return bad("brick element " + std::to_string(e) + " is not a palette index");
        // Walk the tree: every child block inside Nodes and reached once, inner nodes only
        // above side 1, bricks only at sides 2..8 and inside Bricks, constants in the palette.
        std::vector<uint8_t> seen(size_t(nodeCount / 8), 0);
        std::vector<std::pair<uint32_t, uint32_t>> stack{{root, rootShift}};
        while (!stack.empty()) {
            const auto [w, shift] = stack.back();
            stack.pop_back();
            const uint32_t tag = tagOf(w), pl = payloadOf(w);
            if (tag == kTagConst) {
                if (pl >= paletteSize) return bad("constant node with palette index " + std::to_string(pl));
            } else if (tag == kTagBrick) {
                if (shift < 1 || shift > kMaxBrickShift || uint64_t(pl) * 8 + (uint64_t(1) << (3 * shift)) > brickElems)
                    return bad("brick node " + std::to_string(pl) + " of side 2^" + std::to_string(shift) + " is invalid");
            } else if (tag == kTagInner) {
                if (shift == 0 || pl % 8 || uint64_t(pl) + 8 > nodeCount || seen[pl / 8])
                    return bad("inner node with child index " + std::to_string(pl) + " is invalid or shared");
                seen[pl / 8] = 1;
                for (uint32_t o = 0; o < 8; ++o) stack.push_back({loadLe<uint32_t>(p + l.nodes + 4 * (uint64_t(pl) + o)), shift - 1});
            } else {
                return bad("node word with tag 3");
            }
        }
        return Status::ok();
    }

    void adopt(std::vector<uint8_t> payload) {
        mPayload = std::move(payload);
        const uint8_t* p = mPayload.data();
        mRootShift = p[0];
        mElemBits = p[1];
        mRoot = loadLe<uint32_t>(p + 4);
        const OctreeLayout l = layoutFor(loadLe<uint32_t>(p + 8), loadLe<uint64_t>(p + 16), loadLe<uint64_t>(p + 24), mElemBits);
        mPalette = p + l.palette;
        mNodes = p + l.nodes;
        mBricks = p + l.bricks;
    }

    uint32_t mRootShift = 0, mElemBits = 1, mRoot = 0;
    const uint8_t* mPalette = nullptr;
    const uint8_t* mNodes = nullptr;
    const uint8_t* mBricks = nullptr;
};

}  // namespace

std::unique_ptr<Representation> makeOctreeRepresentation(const RepresentationOptions& options) {
    return std::make_unique<OctreeRepresentation>(options);
}

}  // namespace qs::convert::detail
