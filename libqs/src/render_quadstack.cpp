// The CPU reference ray caster of QuadStack (paper §6.2 and §7.1: the ray is solved at the
// gstack level, then the interval level, then the heightfield level, with min–max
// mipmaps after Tevs et al. 2008). It runs on the sections in place — tree, gstack
// table, heightfield directory and payloads, palette, MIPS — and never decodes a volume.
// The algorithm is written down in qs/render.h ("The QuadStack traversal"); this file is
// its reference implementation and is kept portable to GLSL 4.5: per ray a fixed-size
// path of levels and a fixed-size stack of column frames, no allocation, no recursion,
// 32-bit integers and floats except for slab indices (int64 here, int in GLSL with the
// same range checks).
#include <algorithm>
#include <cstring>
#include <mutex>
#include <tuple>
#include <utility>

#include "qs/detail/interval_search.h"
#include "qs/detail/brick_codec.h"
#include "qs/detail/decoded.h"
#include "qs/detail/parallel.h"
#include "qs/detail/render_kernel.h"
#include "qs/mipmap.h"
#include "qs/render.h"

namespace qs {

// The renderer's decoded copies (qs/render.h, RendererOptions).
struct QuadStackRenderer::Decoded {
    std::optional<detail::DecodedHeightfields> heightfields;
    // Brick voxels, each brick's columns one after the other (z fastest, then x, then y),
    // as indices of indexBytes (1, 2 or 4) bytes; brickAt: each brick's first index.
    std::vector<uint8_t> pool;
    std::vector<uint64_t> brickAt;
    uint32_t indexBytes = 1;
    uint64_t brickBytes() const { return pool.size() + brickAt.size() * sizeof(uint64_t); }
};

// The shown extent (qs/render.h): level 0 per column, level k per 2^k × 2^k columns;
// [lo, hi) of voxel z, lo >= hi where nothing is shown; both in one word (two 16-bit
// halves where the depth is below 2^16, else two 32-bit ones), so a texel is one load.
struct QuadStackRenderer::Envelope {
    std::vector<uint8_t> shown;  // the key: per palette index, whether it is shown
    struct Level {
        uint32_t w = 0, h = 0;
        std::vector<uint32_t> narrow;  // lo | hi << 16, when the depth is below 2^16
        std::vector<uint64_t> wide;    // lo | hi << 32, otherwise
        void assign(uint32_t width, uint32_t height, bool isWide) {
            w = width, h = height;
            const size_t n = size_t(uint64_t(w) * h);
            if (isWide)
                wide.assign(n, 0xFFFFFFFFull);  // lo = UINT32_MAX, hi = 0: empty
            else
                narrow.assign(n, 0xFFFFu);
        }
        std::pair<uint32_t, uint32_t> at(size_t n) const {
            if (!narrow.empty()) return {narrow[n] & 0xFFFFu, narrow[n] >> 16};
            return {uint32_t(wide[n]), uint32_t(wide[n] >> 32)};
        }
        void set(size_t n, uint32_t lo, uint32_t hi) {
            if (!narrow.empty())
                narrow[n] = std::min<uint32_t>(lo, 0xFFFFu) | hi << 16;
            else
                wide[n] = lo | uint64_t(hi) << 32;
        }
        uint64_t bytes() const { return 4 * uint64_t(narrow.size()) + 8 * uint64_t(wide.size()); }
    };
    std::vector<Level> levels;
    uint64_t bytes() const {
        uint64_t n = shown.size();
        for (const Level& l : levels) n += l.bytes();
        return n;
    }
};

struct QuadStackRenderer::EnvelopeCache {
    std::mutex mutex;
    std::shared_ptr<const Envelope> last;
};

namespace {

using namespace detail::render;
using layout::Rect;

constexpr uint32_t kMaxLevels = 34;    // real and virtual depth <= 32 for 32-bit dims
// Regions of at most 16 × 16 columns are walked level by level and, near the layer
// boundaries, column by column (walkRegion): below that size, analysing the children
// costs more than the empty space it can prove (measured on the battery family, composite
// mode).
constexpr uint32_t kColumnRegion = 16;
constexpr float kSlabMargin = 1.0f / 64.0f;  // voxels; the z of a crossing is off by far less

inline uint32_t ceilLog2(uint32_t n) { return n <= 1 ? 0 : 32u - uint32_t(__builtin_clz(n - 1)); }

// One level of the traversal's path.
// Over a region, gstack level j is *exact* when the ray's part in the region lies in one
// wildcard of that level in every column: the whole part is resolved below, and the
// analysis and the column walks can start at level j + 1. A subregion's ray part is a
// sub-range of its parent's, so exactness passes down to children.
// Left uninitialised (a ray's path array is not cleared): descend() and pathToLeaf() set
// what they reach.
struct Level {
    Rect rect;
    uint32_t node;        // the deepest real node whose rectangle contains rect
    uint32_t exact;       // leading exact gstack levels, from the parent's analysis
    uint32_t childExact;  // the same as this region's own analysis found it
};

// kBrick: the ray's part in the region lies inside one brick interval in every column (the
// levels above exact), so it is a voxel DDA over the region's box in that brick.
enum class Verdict : uint8_t { kEmpty, kCovered, kRefine, kBrick };
struct Analysis {
    Verdict verdict = Verdict::kEmpty;
    uint32_t attr = 0;   // kCovered: palette index; kBrick: the brick interval's Attr
    uint32_t node = 0;   // kBrick: the node whose gstack holds the interval
    uint32_t exact = 0;  // leading exact levels over the region
};

// The last results for a few heightfield records, during one region analysis or one column
// walk: wildcard chains share heightfields between levels (a gap's top is its parent's
// interval's top), so the same record is often asked for again at the next level.
template <typename V>
struct HfCache {
    static constexpr uint32_t kSize = 8;
    uint32_t key[kSize] = {UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX, UINT32_MAX};
    V value[kSize];
};

// The frame-constant part: section pointers, mipmaps, texels per palette index.
class Caster {
public:
    Caster(const QuadStack& q, std::span<const uint8_t> mips, const QuadStackRenderer::Decoded* decoded,
           const QuadStackRenderer::Envelope* envelope, const RenderSettings& s, const Box& clip)
        : mNodes(q.sections().nodes.data()),
          mIv(q.sections().intervals.data()),
          mHfs(decoded && decoded->heightfields ? decoded->heightfields->directory.data()
                                                : q.sections().heightfields.data()),
          mHdata(decoded && decoded->heightfields ? decoded->heightfields->data.data()
                                                  : q.sections().heightfieldData.data()),
          mMips(mips.data()),
          mDims(q.dims()),
          mClip(clip),
          mSurface(s.mode == RenderMode::kSurface),
          mQs(&q),
          mEnv(envelope) {
        if (q.brickCount()) mNodeRects = q.nodeRects();
        if (decoded && !decoded->pool.empty()) mPool = decoded;
        const auto palette = q.sections().palette;
        mTexels.reserve(palette.size());
        for (uint32_t v : palette) mTexels.push_back(makeTexel(s.tf.lookup(v)));
    }

    template <typename Sink>
    void cast(const Ray& r, const RayRange& rr, Sink& sink) const;

    // False when the shown extent proves that the ray over [a, b) meets nothing shown in the
    // columns of R (its z range, widened by kSlabMargin as in analyse(), misses the extent).
    bool mayShow(const Ray& r, const Rect& R, float a, float b) const {
        if (!mEnv) return true;
        const uint32_t k = std::min<uint32_t>(ceilLog2(std::max(R.w, R.h)), uint32_t(mEnv->levels.size()) - 1);
        const QuadStackRenderer::Envelope::Level& L = mEnv->levels[k];
        const uint32_t tx0 = R.x0 >> k, tx1 = (R.x0 + R.w - 1) >> k, ty0 = R.y0 >> k, ty1 = (R.y0 + R.h - 1) >> k;
        uint32_t lo = UINT32_MAX, hi = 0;
        for (uint32_t ty = ty0; ty <= ty1; ++ty)
            for (uint32_t tx = tx0; tx <= tx1; ++tx) {
                const auto [l, h] = L.at(size_t(ty) * L.w + tx);
                lo = std::min(lo, l), hi = std::max(hi, h);
            }
        return zRangeMeets(r, a, b, lo, hi);
    }
    bool mayShowColumn(const Ray& r, uint32_t x, uint32_t y, float a, float b) const {
        if (!mEnv) return true;
        const QuadStackRenderer::Envelope::Level& L = mEnv->levels[0];
        const auto [lo, hi] = L.at(size_t(y) * L.w + x);
        return zRangeMeets(r, a, b, lo, hi);
    }
    // The start of the ray's range after the prefix that the shown extent proves empty: a
    // 2D walk of the extent's pyramid along the ray (Tevs et al. 2008's maximum mipmaps,
    // with a minimum as well), from the entry column: a texel whose extent the ray's z
    // range over it misses is crossed in one step (and the walk goes a level coarser),
    // otherwise a level finer; it stops at the first column that may hold something shown
    // (or after a bounded number of steps, where the traversal takes over at the same t).
    float skipEmptyPrefix(const Ray& r, float t, float tOut) const {
        // From the entry column up: a ray that meets something shown at once (a solid side)
        // pays one test. The texel (tx, ty) of level k is the one the ray is in just after
        // t (its entry crossings at or before t, its exits after): a step leaves it through
        // the face of the earlier exit (both at a corner), a finer level takes the child on
        // the ray's side of the split planes, a coarser one the parent.
        const uint32_t top = uint32_t(mEnv->levels.size()) - 1;
        uint32_t k = 0;
        int64_t tx = std::clamp<int64_t>(slabAfter(r, 0, t), 0, int64_t(mDims.w) - 1);
        int64_t ty = std::clamp<int64_t>(slabAfter(r, 1, t), 0, int64_t(mDims.h) - 1);
        for (uint32_t step = 0; step < 4096 && t < tOut; ++step) {
            const QuadStackRenderer::Envelope::Level& L = mEnv->levels[k];
            const int64_t x0 = tx << k, y0 = ty << k;
            const int64_t x1 = std::min<int64_t>(x0 + (int64_t(1) << k), mDims.w);
            const int64_t y1 = std::min<int64_t>(y0 + (int64_t(1) << k), mDims.h);
            const float ex = rangeExit(r, 0, x0, x1), ey = rangeExit(r, 1, y0, y1);
            const float tExit = std::min(std::min(ex, ey), tOut);
            const auto [lo, hi] = L.at(size_t(ty) * L.w + size_t(tx));
            if (zRangeMeets(r, t, tExit, lo, hi)) {
                if (k == 0) return t;
                --k;
                const int64_t mx = x0 + (int64_t(1) << k), my = y0 + (int64_t(1) << k);
                tx = 2 * tx + (mx < x1 && (r.pos[0] ? planeT(r, 0, mx) <= t : planeT(r, 0, mx) > t));
                ty = 2 * ty + (my < y1 && (r.pos[1] ? planeT(r, 1, my) <= t : planeT(r, 1, my) > t));
                continue;
            }
            if (!(tExit > t)) return t;
            t = tExit;
            if (!(t < tOut)) return t;
            if (ex == tExit) tx += r.pos[0] ? 1 : -1;
            if (ey == tExit) ty += r.pos[1] ? 1 : -1;
            if (tx < 0 || ty < 0 || tx >= int64_t(L.w) || ty >= int64_t(L.h)) return t;
            if (k < top) ++k, tx >>= 1, ty >>= 1;
        }
        return t;
    }
    static bool zRangeMeets(const Ray& r, float a, float b, uint32_t lo, uint32_t hi) {
        if (lo >= hi) return false;
        const float za = r.o[2] + a * r.d[2], zb = r.o[2] + b * r.d[2];
        // In double: heights above 2^24 do not round.
        return double(std::max(za, zb)) + kSlabMargin >= double(lo) && double(std::min(za, zb)) - kSlabMargin < double(hi);
    }

private:
    uint32_t word(uint64_t i) const {
        uint32_t v;
        std::memcpy(&v, mMips + 4 * i, 4);
        return v;
    }

    // Exact top of interval i at column (x, y).
    uint32_t topAt(uint32_t i, const Level* lv, uint32_t x, uint32_t y, HfCache<uint32_t>& cache) const {
        const uint32_t t = mIv[i].top;
        if (t & layout::kInlineTop) return t & layout::kMaxInlineHeight;
        const uint32_t slot = t % HfCache<uint32_t>::kSize;
        if (cache.key[slot] == t) return cache.value[slot];
        const layout::HeightfieldRecord& rec = mHfs[t];
        const Rect& dom = lv[rec.depth].rect;
        cache.key[slot] = t;
        return cache.value[slot] = heightfieldSample(rec, mHdata + rec.offset, dom.w, x - dom.x0, y - dom.y0);
    }

    // Bounds of the top of interval i over the columns of R, from the mipmaps: the level
    // whose texels are at least R's size, so R overlaps at most 2 × 2 of them.
    MinMax topRange(uint32_t i, const Level* lv, const Rect& R, HfCache<MinMax>& cache) const {
        const uint32_t t = mIv[i].top;
        if (t & layout::kInlineTop) {
            const uint32_t h = t & layout::kMaxInlineHeight;
            return {h, h};
        }
        const uint32_t slot = t % HfCache<MinMax>::kSize;
        if (cache.key[slot] == t) return cache.value[slot];
        cache.key[slot] = t;
        return cache.value[slot] = mipRange(t, lv, R);
    }

    MinMax mipRange(uint32_t t, const Level* lv, const Rect& R) const {
        const layout::HeightfieldRecord& rec = mHfs[t];
        if (rec.codec == uint8_t(layout::HfCodec::kConstant)) return {rec.base, rec.base};
        const Rect& dom = lv[rec.depth].rect;
        const uint64_t e = kMipmapHeaderWords + uint64_t(t) * kMipmapEntryWords;
        const uint32_t info = word(e + 1), base = word(e + 2);
        const uint32_t levels = info & 0xFFu, first = (info >> 8) & 0xFFu, valueBytes = (info >> 16) & 0xFFu;
        if (levels == 0) return {0, mDims.d};  // no levels for a referenced field: only in a damaged file
        const uint32_t k = std::min(std::max(ceilLog2(std::max(R.w, R.h)), first) - first, levels - 1);
        const uint32_t l = first + k;
        const uint64_t at = word(uint64_t(word(e)) + k);
        const uint64_t levelW = (uint64_t(dom.w) + (uint64_t(1) << l) - 1) >> l;
        const uint64_t lx = R.x0 - dom.x0, ly = R.y0 - dom.y0;
        const uint64_t tx0 = lx >> l, tx1 = (lx + R.w - 1) >> l, ty0 = ly >> l, ty1 = (ly + R.h - 1) >> l;
        uint32_t mn = UINT32_MAX, mx = 0;
        for (uint64_t ty = ty0; ty <= ty1; ++ty)
            for (uint64_t tx = tx0; tx <= tx1; ++tx) {
                const uint64_t n = ty * levelW + tx;
                uint32_t a, b;
                if (valueBytes == 1) {
                    const uint32_t half = word(at + n / 2) >> (16 * (n % 2));
                    a = half & 0xFFu, b = (half >> 8) & 0xFFu;
                } else if (valueBytes == 2) {
                    const uint32_t v = word(at + n);
                    a = v & 0xFFFFu, b = v >> 16;
                } else {
                    a = word(at + 2 * n), b = word(at + 2 * n + 1);
                }
                mn = std::min(mn, a), mx = std::max(mx, b);
            }
        return {mn + base, mx + base};
    }

    Analysis analyse(const Ray& r, const Level* lv, uint32_t k, uint32_t D, float a, float b) const;
    // The z slabs the ray meets over (a, b), widened by a margin far above float rounding
    // instead of being corrected crossing by crossing (a wider window only makes a verdict
    // more cautious), within the clip box.
    std::pair<int64_t, int64_t> window(const Ray& r, float a, float b) const {
        const float za = r.o[2] + a * r.d[2], zb = r.o[2] + b * r.d[2];
        return {std::max<int64_t>(int64_t(std::floor(std::max(std::min(za, zb) - kSlabMargin, -1.0f))), mClip.z0),
                std::min<int64_t>(int64_t(std::floor(std::min(std::max(za, zb) + kSlabMargin, kMaxPosition))),
                                  int64_t(mClip.z1) - 1)};
    }
    // The intervals a column walk may meet at its first level (all when hi < lo).
    struct Span {
        uint32_t lo = 1, hi = 0;
    };
    template <typename Sink>
    bool walkColumns(const Ray& r, Level* lv, uint32_t k, uint32_t D, uint32_t j0, Span span, float a, float b,
                     Sink& sink) const;
    template <typename Sink>
    bool walkRegion(const Ray& r, Level* lv, uint32_t k, uint32_t D, uint32_t j, float a, float b, Sink& sink) const;
    // Fills lv[d + 1 ..] with the real nodes below lv[d] that contain column (x, y); returns
    // the depth of the leaf reached.
    uint32_t pathToLeaf(Level* lv, uint32_t d, uint32_t x, uint32_t y) const {
        for (uint32_t c; d + 1 < kMaxLevels && (c = mNodes[lv[d].node].firstChild) != 0; ++d) {
            const uint32_t ci = layout::childIndexOf(lv[d].rect, x, y);
            lv[d + 1].rect = layout::childRect(lv[d].rect, ci);
            lv[d + 1].node = c + ci;
        }
        return d;
    }
    template <typename Sink>
    bool walkColumn(const Ray& r, const Level* lv, uint32_t D, uint32_t j0, Span span, uint32_t x, uint32_t y,
                    float a, float b, Sink& sink) const;

    const layout::Node* mNodes;
    const layout::Interval* mIv;
    const layout::HeightfieldRecord* mHfs;
    const uint8_t* mHdata;
    const uint8_t* mMips;
    Dims mDims;
    Box mClip;
    bool mSurface;
    const QuadStack* mQs;
    const QuadStackRenderer::Envelope* mEnv;            // the shown extent, when not null
    const QuadStackRenderer::Decoded* mPool = nullptr;  // bricks decoded, when not null
    std::vector<Rect> mNodeRects;  // where the file has bricks: a brick's domain is its node's rectangle
    std::vector<TfTexel> mTexels;

    // The piece [p0, p1) of column (x, y) inside brick interval `attr` of node n, voxel by
    // voxel (each with its palette index, as the dense DDA meets them).
    template <typename Sink>
    bool walkBrick(const Ray& r, uint32_t n, uint32_t attr, uint32_t x, uint32_t y, float p0, float p1, Sink& sink) const {
        const Rect& rect = mNodeRects[n];
        const auto& sec = mQs->sections();
        const uint32_t b = attr - layout::kBrickAttr;
        const layout::BrickRecord& rec = sec.bricks[b];
        if (mPool) {
            // The column's voxels, consecutive in the pool.
            const uint64_t column = mPool->brickAt[b] + (uint64_t(y - rect.y0) * rect.w + (x - rect.x0)) * rec.depth;
            return withPoolIndex([&](auto index) {
                return marchBrick(r, rec, x, y, p0, p1, sink, [&](uint32_t z) { return index(column + z); });
            });
        }
        const detail::brick::BrickView view(sec.brickData.data() + rec.offset, {rect.w, rect.h, rec.depth}, mQs->type());
        return marchBrick(r, rec, x, y, p0, p1, sink,
                          [&](uint32_t z) { return view.sample(x - rect.x0, y - rect.y0, z); });
    }
    // The ray over [a, b) in region R, inside brick interval `attr` of node n in every
    // column of R: a voxel DDA over R's columns, as the dense DDA meets the voxels (the
    // same pieces, keyed by palette index). Before the first shown piece the columns that
    // the shown extent proves empty are crossed first.
    template <typename Sink>
    bool brickDda(const Ray& r, uint32_t n, uint32_t attr, const Rect& R, float a, float b, Sink& sink) const {
        if (!sink.started()) a = firstColumnMayShow(r, R, a, b);
        if (!(a < b)) return false;
        const Rect& rect = mNodeRects[n];
        const auto& sec = mQs->sections();
        const uint32_t bi = attr - layout::kBrickAttr;
        const layout::BrickRecord& rec = sec.bricks[bi];
        // The box spans the clip box's z: a voxel outside the brick's z range (only in a
        // file whose brick misses its interval's range) adds nothing, as in walkBrick.
        const int64_t b0[3] = {R.x0, R.y0, mClip.z0};
        const int64_t b1[3] = {int64_t(R.x0) + R.w, int64_t(R.y0) + R.h, mClip.z1};
        const int64_t z0 = rec.z0, z1 = int64_t(rec.z0) + rec.depth;
        constexpr uint32_t kOutside = kNoKey - 1;  // no palette index: an empty texel
        auto texelOf = [&](uint32_t i) { return i < mTexels.size() ? mTexels[i] : TfTexel{}; };
        if (mPool) {
            const uint64_t base = mPool->brickAt[bi];
            const uint64_t w = rect.w, d = rec.depth;
            auto at = [&](int64_t x, int64_t y, int64_t z) {
                return base + (uint64_t(y - rect.y0) * w + uint64_t(x - rect.x0)) * d + uint64_t(z - z0);
            };
            return withPoolIndex([&](auto index) {
                return voxelDda(r, b0, b1, a, b, sink,
                                [&](int64_t x, int64_t y, int64_t z) { return z < z0 || z >= z1 ? kOutside : index(at(x, y, z)); },
                                texelOf);
            });
        }
        const detail::brick::BrickView view(sec.brickData.data() + rec.offset, {rect.w, rect.h, rec.depth}, mQs->type());
        return voxelDda(r, b0, b1, a, b, sink,
                        [&](int64_t x, int64_t y, int64_t z) {
                            return z < z0 || z >= z1
                                       ? kOutside
                                       : view.sample(uint32_t(x - rect.x0), uint32_t(y - rect.y0), uint32_t(z - z0));
                        },
                        texelOf);
    }
    // The t where the ray over [a, b) enters the first column of R that the shown extent
    // does not prove empty (b when there is none; a without an extent).
    float firstColumnMayShow(const Ray& r, const Rect& R, float a, float b) const {
        if (!mEnv) return a;
        return crossColumns(r, R, a, b, [&](uint32_t x, uint32_t y, float t0, float t1) {
            return mayShowColumn(r, x, y, t0, t1);
        });
    }
    // The columns of R that the ray crosses over [a, b), in order (a 2D DDA): fn(x, y, t0,
    // t1) for each piece of positive length, until fn returns true; returns that piece's
    // t0, or b.
    template <typename Fn>
    static float crossColumns(const Ray& r, const Rect& R, float a, float b, Fn&& fn) {
        int64_t c[2] = {std::clamp<int64_t>(slabAfter(r, 0, a), R.x0, int64_t(R.x0) + R.w - 1),
                        std::clamp<int64_t>(slabAfter(r, 1, a), R.y0, int64_t(R.y0) + R.h - 1)};
        float t = a;
        for (;;) {
            const float ex = slabExit(r, 0, c[0]), ey = slabExit(r, 1, c[1]);
            const float te = std::min(std::min(ex, ey), b);
            if (te > t && fn(uint32_t(c[0]), uint32_t(c[1]), t, te)) return t;
            if (te >= b) return b;
            const int axis = ex == te ? 0 : 1;
            c[axis] += r.pos[axis] ? 1 : -1;
            if (c[0] < R.x0 || c[0] >= int64_t(R.x0) + R.w || c[1] < R.y0 || c[1] >= int64_t(R.y0) + R.h) return b;
            t = te;
        }
    }
    // f(index), index(i) the decoded pool's i-th palette index, read at the pool's width.
    template <typename F>
    decltype(auto) withPoolIndex(F&& f) const {
        const uint8_t* pool = mPool->pool.data();
        switch (mPool->indexBytes) {
            case 1: return f([pool](uint64_t i) { return uint32_t(pool[i]); });
            case 2:
                return f([pool](uint64_t i) {
                    uint16_t v;
                    std::memcpy(&v, pool + 2 * i, 2);
                    return uint32_t(v);
                });
            default:
                return f([pool](uint64_t i) {
                    uint32_t v;
                    std::memcpy(&v, pool + 4 * i, 4);
                    return v;
                });
        }
    }
    // The march of walkBrick; valueAt(z) is the brick's voxel at brick-relative z.
    template <typename Sink, typename ValueAt>
    bool marchBrick(const Ray& r, const layout::BrickRecord& rec, uint32_t x, uint32_t y, float p0, float p1,
                    Sink& sink, ValueAt&& valueAt) const {
        int64_t z = slabAfter(r, 2, p0);
        float t = p0;
        for (;;) {
            const float te = std::min(slabExit(r, 2, z), p1);
            if (te > t && z >= rec.z0 && z - rec.z0 < rec.depth) {
                const uint32_t i = valueAt(uint32_t(z - rec.z0));
                if (i < mTexels.size() && sink.add(i, mTexels[i], t, te, [&] { return voxelEntryAxis(r, x, y, z, t); }))
                    return true;
            }
            if (te >= p1) return false;
            z += r.pos[2] ? 1 : -1;
            t = te;
        }
    }
};

Analysis Caster::analyse(const Ray& r, const Level* lv, uint32_t k, uint32_t D, float a, float b) const {
    const Rect& R = lv[k].rect;
    // EMPTY and COVERED are proved for the window, a superset of the ray's slabs.
    int64_t wLo, wHi;
    std::tie(wLo, wHi) = window(r, a, b);
    HfCache<MinMax> ranges;
    Analysis out;
    out.exact = lv[k].exact;
    const uint32_t last = std::min(k, D);
    // While every level above is exact the window is exactly the ray's slab range; after
    // a level that narrowed it to a wildcard's bounds it is only a superset (safe for
    // EMPTY and REFINE, not for COVERED).
    bool certain = true;
    for (uint32_t j = lv[k].exact; j <= last; ++j) {
        const uint32_t n = lv[j].node;
        const uint32_t ib = mNodes[n].firstInterval, ie = mNodes[n + 1].firstInterval;
        const bool refinable = j == k && mNodes[n].firstChild != 0;
        if (ib == ie) {  // everything here is resolved below
            if (certain) out.exact = j + 1;
            if (j == last) {
                out.verdict = refinable ? Verdict::kRefine : Verdict::kEmpty;
                return out;
            }
            continue;
        }
        // The first interval whose top can be above the window's lowest slab.
        const uint32_t lo = detail::firstIntervalAbove(
            ib, ie, [&](uint32_t i) { return int64_t(topRange(i, lv, R, ranges).max) > wLo; });
        if (lo == ie) return out;  // nothing reaches the window (only in a damaged tree)
        MinMax below = lo > ib ? topRange(lo - 1, lv, R, ranges) : MinMax{0, 0};
        uint32_t touched = 0;
        bool wildcard = false, shown = false, firstCovers = false;
        int64_t nLo = INT64_MAX, nHi = INT64_MIN;
        for (uint32_t i = lo; i < ie; ++i) {
            if (int64_t(below.min) > wHi) break;  // this interval and all above start above the window
            const MinMax top = topRange(i, lv, R, ranges);
            ++touched;
            const bool covers = int64_t(below.max) <= wLo && int64_t(top.min) > wHi;
            if (touched == 1) firstCovers = covers;
            const uint32_t attr = mIv[i].attr;
            if (attr == layout::kWildcard) {
                wildcard = true;
                if (shown) break;
                nLo = std::min(nLo, std::max<int64_t>(wLo, below.min));
                nHi = std::max(nHi, std::min<int64_t>(wHi, int64_t(top.max) - 1));
            } else if (layout::isBrickAttr(attr) || mTexels[attr].k != 0.0f) {
                shown = true;
                break;  // the first shown terminal settles it
            }
            below = top;
        }
        if (shown) {
            if (certain && touched == 1 && firstCovers && layout::isBrickAttr(mIv[lo].attr)) {
                out.verdict = Verdict::kBrick;
                out.attr = mIv[lo].attr;
                out.node = n;
            } else if (certain && touched == 1 && firstCovers && !mSurface) {
                out.verdict = Verdict::kCovered;
                out.attr = mIv[lo].attr;
            } else {
                out.verdict = Verdict::kRefine;
            }
            return out;
        }
        if (!wildcard) return out;  // only hidden terminals: empty
        const bool wildcardCovers = touched == 1 && firstCovers;
        certain = certain && touched == 1 && wildcardCovers;
        if (certain) out.exact = j + 1;
        if (j == last) {
            out.verdict = refinable ? Verdict::kRefine : Verdict::kEmpty;
            return out;
        }
        wLo = nLo, wHi = nHi;
    }
    return out;
}

template <typename Sink>
bool Caster::walkColumn(const Ray& r, const Level* lv, uint32_t D, uint32_t j0, Span span, uint32_t x, uint32_t y,
                        float a, float b, Sink& sink) const {
    struct Frame {
        uint32_t j, i, ib, ie;
        float p0, pb;    // start of interval i's piece, end of the level's range
        uint32_t known;  // the height that ends interval i's piece, when the search sampled it
        bool hasKnown;
    };
    Frame st[kMaxLevels];
    int sp = -1;
    HfCache<uint32_t> samples;
    const bool up = r.pos[2];
    // Opens level j for the range [pa, pb): the interval the ray is in just after pa.
    auto open = [&](uint32_t j, float pa, float pb) {
        while (j <= D && mNodes[lv[j].node].firstInterval == mNodes[lv[j].node + 1].firstInterval) ++j;
        if (j > D) return;
        const uint32_t n = lv[j].node;
        const uint32_t ib = mNodes[n].firstInterval, ie = mNodes[n + 1].firstInterval;
        const int64_t s = std::clamp<int64_t>(slabAfter(r, 2, pa), mClip.z0, int64_t(mClip.z1) - 1);
        uint32_t lo = ib, hi = ie;
        if (j == j0 && span.lo <= span.hi) lo = span.lo, hi = span.hi;  // the last candidate needs no test
        uint32_t hiTop = 0, loBottom = 0;  // tops of the last hi and of lo - 1, once sampled
        bool hiKnown = false, loKnown = false;
        while (lo < hi) {
            const uint32_t mid = lo + (hi - lo) / 2;
            const uint32_t top = topAt(mid, lv, x, y, samples);
            if (int64_t(top) > s)
                hi = mid, hiTop = top, hiKnown = true;
            else
                lo = mid + 1, loBottom = top, loKnown = true;
        }
        if (lo == ie) return;
        st[++sp] = {j, lo, ib, ie, pa, pb, up ? hiTop : loBottom, up ? hiKnown : loKnown};
    };
    open(j0, a, b);
    while (sp >= 0) {
        Frame& f = st[sp];
        const uint32_t j = f.j, i = f.i;
        const float p0 = f.p0;
        float p1;
        bool lastPiece;
        if (up) {
            p1 = std::min(f.pb, planeT(r, 2, f.hasKnown ? f.known : topAt(i, lv, x, y, samples)));
            lastPiece = !(p1 < f.pb) || i + 1 == f.ie;
        } else {
            p1 = i > f.ib ? std::min(f.pb, planeT(r, 2, f.hasKnown ? f.known : topAt(i - 1, lv, x, y, samples))) : f.pb;
            lastPiece = !(p1 < f.pb) || i == f.ib;
        }
        f.hasKnown = false;
        if (lastPiece) {
            --sp;
        } else {
            f.i = up ? i + 1 : i - 1;
            f.p0 = std::max(p0, p1);
        }
        if (!(p1 > p0)) continue;
        const uint32_t attr = mIv[i].attr;
        if (layout::isBrickAttr(attr)) {
            if (walkBrick(r, lv[j].node, attr, x, y, p0, p1, sink)) return true;
        } else if (attr != layout::kWildcard) {
            if (sink.add(attr, mTexels[attr], p0, p1, [&] { return columnEntryAxis(r, x, y, p0); })) return true;
        } else if (j < D && sp + 1 < int(kMaxLevels)) {
            open(j + 1, p0, p1);
        }
    }
    return false;
}

template <typename Sink>
bool Caster::walkColumns(const Ray& r, Level* lv, uint32_t k, uint32_t D, uint32_t j0, Span span, float a,
                         float b, Sink& sink) const {
    // A region above the leaves is walked with each column's own path below it.
    const bool ownPaths = k == D && mNodes[lv[k].node].firstChild != 0;
    bool finished = false;
    crossColumns(r, lv[k].rect, a, b, [&](uint32_t cx, uint32_t cy, float t0, float t1) {
        if (!sink.started() && !mayShowColumn(r, cx, cy, t0, t1)) return false;
        const uint32_t Dc = ownPaths ? pathToLeaf(lv, k, cx, cy) : D;
        return finished = walkColumn(r, lv, Dc, j0, span, cx, cy, t0, t1, sink);
    });
    return finished;
}

// A small region from gstack level j on (the levels above resolved for the ray over
// [a, b) in every column of R): where the ray's z lies above the highest bottom and below
// the lowest top of one of level j's intervals over the region (the mipmaps' bounds),
// every voxel it meets is in that interval, so that part is one piece (a brick's: a voxel
// DDA), or, for a wildcard, the same walk one level down; only the parts near the
// boundaries are walked column by column. A piece split where the dense DDA's is not
// merges again in the sink (same key, contiguous t), and every end of a part is a plane
// crossing, so the pieces are the dense DDA's.
template <typename Sink>
bool Caster::walkRegion(const Ray& r, Level* lv, uint32_t k, uint32_t D, uint32_t j, float a, float b,
                        Sink& sink) const {
    const uint32_t last = std::min(k, D);
    while (j <= last && mNodes[lv[j].node].firstInterval == mNodes[lv[j].node + 1].firstInterval) ++j;
    if (j > last) return walkColumns(r, lv, k, D, j, Span{}, a, b, sink);  // the columns' own paths, if any
    const Rect& R = lv[k].rect;
    const uint32_t n = lv[j].node, ib = mNodes[n].firstInterval, ie = mNodes[n + 1].firstInterval;
    const std::pair<int64_t, int64_t> w = window(r, a, b);
    const int64_t wLo = w.first, wHi = w.second;
    HfCache<MinMax> ranges;
    const uint32_t lo = detail::firstIntervalAbove(
        ib, ie, [&](uint32_t i) { return int64_t(topRange(i, lv, R, ranges).max) > wLo; });
    if (lo == ie) return false;  // nothing reaches the window (only in a damaged tree)
    uint32_t hi = lo;
    for (uint32_t i = lo + 1; i < ie && int64_t(topRange(i - 1, lv, R, ranges).min) <= wHi; ++i) hi = i;
    const Span span{lo, hi};
    const bool up = r.pos[2];
    float t = a;
    for (uint32_t s = 0; s <= hi - lo && t < b; ++s) {
        const uint32_t i = up ? lo + s : hi - s;
        const uint32_t zLo = i > ib ? topRange(i - 1, lv, R, ranges).max : 0;  // the part [zLo, zHi) of z
        const uint32_t zHi = topRange(i, lv, R, ranges).min;
        if (zLo >= zHi) continue;
        const float c0 = std::max(t, planeT(r, 2, up ? zLo : zHi)), c1 = std::min(b, planeT(r, 2, up ? zHi : zLo));
        if (!(c1 > c0)) continue;
        if (c0 > t && walkColumns(r, lv, k, D, j, span, t, c0, sink)) return true;
        const uint32_t attr = mIv[i].attr;
        if (attr == layout::kWildcard) {
            if (j < last ? walkRegion(r, lv, k, D, j + 1, c0, c1, sink) : walkColumns(r, lv, k, D, j + 1, Span{}, c0, c1, sink))
                return true;
        } else if (layout::isBrickAttr(attr)) {
            if (brickDda(r, n, attr, R, c0, c1, sink)) return true;
        } else if (sink.add(attr, mTexels[attr], c0, c1,
                            [&] { return columnEntryAxis(r, slabAfter(r, 0, c0), slabAfter(r, 1, c0), c0); })) {
            return true;
        }
        t = c1;
    }
    return t < b && walkColumns(r, lv, k, D, j, span, t, b, sink);
}

template <typename Sink>
void Caster::cast(const Ray& r, const RayRange& rr, Sink& sink) const {
    Level lv[kMaxLevels];
    lv[0] = {{0, 0, mDims.w, mDims.h}, 0, 0, 0};
    uint32_t k = 0, D = 0;
    const float tOut = rr.tOut;
    float t = mEnv ? skipEmptyPrefix(r, rr.tIn, tOut) : rr.tIn;
    if (!(t < tOut)) return;
    auto inside = [&](const Rect& R, float at) {
        return insideAfter(r, 0, R.x0, int64_t(R.x0) + R.w, at) && insideAfter(r, 1, R.y0, int64_t(R.y0) + R.h, at);
    };
    // Level k + 1 := the child of lv[k] that contains the ray just after t.
    auto descend = [&] {
        const Rect& P = lv[k].rect;
        uint32_t ix = 0, iy = 0;
        // The split planes x0 + ceil(w / 2), y0 + ceil(h / 2) in 64 bits (spec §8.1).
        if (P.w > 1) {
            const float tx = planeT(r, 0, int64_t(P.x0) + (int64_t(P.w) + 1) / 2);
            ix = r.pos[0] ? tx <= t : tx > t;
        }
        if (P.h > 1) {
            const float ty = planeT(r, 1, int64_t(P.y0) + (int64_t(P.h) + 1) / 2);
            iy = r.pos[1] ? ty <= t : ty > t;
        }
        const uint32_t ci = iy * (P.w > 1 ? 2 : 1) + ix;
        Level& c = lv[k + 1];
        c.rect = layout::childRect(P, ci);
        const uint32_t firstChild = mNodes[lv[k].node].firstChild;
        if (k == D && firstChild != 0) {
            c.node = firstChild + ci;
            D = k + 1;
        } else {
            c.node = lv[k].node;
        }
        c.exact = lv[k].childExact;
        ++k;
    };
    // The entry column first, exactly: where the ray meets something shown at once (a solid
    // side or bottom of the volume) this settles it without analysing the regions above.
    {
        const uint32_t cx = uint32_t(std::clamp<int64_t>(slabAfter(r, 0, t), 0, int64_t(mDims.w) - 1));
        const uint32_t cy = uint32_t(std::clamp<int64_t>(slabAfter(r, 1, t), 0, int64_t(mDims.h) - 1));
        const float tc = std::min(std::min(slabExit(r, 0, cx), slabExit(r, 1, cy)), tOut);
        if (mayShowColumn(r, cx, cy, t, tc)) {
            const uint32_t d = pathToLeaf(lv, 0, cx, cy);
            if (walkColumn(r, lv, d, 0, Span{}, cx, cy, t, tc, sink)) return;
        }
        t = tc;
        if (!(t < tOut)) return;
    }
    for (;;) {
        const Rect& R = lv[k].rect;
        const float tExit = std::min(std::min(rangeExit(r, 0, R.x0, int64_t(R.x0) + R.w),
                                              rangeExit(r, 1, R.y0, int64_t(R.y0) + R.h)),
                                     tOut);
        Analysis an;  // kEmpty where the shown extent proves it
        an.exact = lv[k].exact;
        if (sink.started() || mayShow(r, R, t, tExit)) an = analyse(r, lv, k, D, t, tExit);
        lv[k].childExact = an.exact;
        if (an.verdict == Verdict::kRefine) {
            const bool small = R.w <= kColumnRegion && R.h <= kColumnRegion;
            if (!small && k + 1 < kMaxLevels) {
                descend();
                continue;
            }
            if (small ? walkRegion(r, lv, k, D, an.exact, t, tExit, sink)
                      : walkColumns(r, lv, k, D, an.exact, Span{}, t, tExit, sink))
                return;
        } else if (an.verdict == Verdict::kCovered) {
            if (sink.add(an.attr, mTexels[an.attr], t, tExit, [] { return kNoAxis; })) return;
        } else if (an.verdict == Verdict::kBrick) {
            if (brickDda(r, an.node, an.attr, R, t, tExit, sink)) return;
        }
        // Advance past R: up to the level that contains the rest of the ray, then into its child.
        t = tExit;
        if (!(t < tOut)) return;
        while (k > 0 && !inside(lv[k].rect, t)) --k;
        D = std::min(D, k);
        if (!inside(lv[k].rect, t) || k + 1 >= kMaxLevels) return;
        descend();
    }
}

}  // namespace

Expected<QuadStackRenderer> QuadStackRenderer::create(const QuadStack& q, unsigned threads) {
    RendererOptions o;
    o.threads = threads;
    return create(q, o);
}

namespace {

// The bricks of q decoded into a pool (QuadStackRenderer::Decoded) when it fits `budget`.
void decodeBricks(const QuadStack& q, uint64_t budget, unsigned threads, QuadStackRenderer::Decoded& d) {
    const uint64_t count = q.brickCount();
    if (!count) return;
    const QuadStackSections& s = q.sections();
    const std::vector<Rect> rects = detail::brickRects(q);
    uint64_t voxels = 0;
    d.brickAt.resize(size_t(count));
    for (uint64_t b = 0; b < count; ++b) {
        d.brickAt[b] = voxels;
        voxels += uint64_t(rects[b].w) * rects[b].h * s.bricks[b].depth;
    }
    // Indices of a valid file are below the palette's size; one of a damaged file that is
    // not must stay distinct from every palette index (the march skips it), so the width
    // is the largest index's.
    std::vector<uint32_t> maxIndex(size_t(count), 0);
    const uint32_t paletteMax = s.palette.empty() ? 0 : uint32_t(s.palette.size() - 1);
    const auto widthOf = [](uint32_t m) { return m < 256u ? 1u : m < 65536u ? 2u : 4u; };
    if (voxels * widthOf(paletteMax) + count * sizeof(uint64_t) > budget) return d.brickAt.clear();
    detail::parallelFor(count, threads, [&](uint64_t b) { maxIndex[b] = detail::largestBrickIndex(q, b, rects[b]); });
    const uint32_t width = widthOf(std::max(paletteMax, *std::max_element(maxIndex.begin(), maxIndex.end())));
    if (voxels * width + count * sizeof(uint64_t) > budget) return d.brickAt.clear();
    d.indexBytes = width;
    d.pool.assign(size_t(voxels * width), 0);
    detail::parallelFor(count, threads, [&](uint64_t b) {
        std::vector<uint32_t> v;
        detail::decodeBrick(q, b, rects[b], true, v);
        uint8_t* dst = d.pool.data() + d.brickAt[b] * width;
        for (size_t k = 0; k < v.size(); ++k) {
            if (width == 1) dst[k] = uint8_t(v[k]);
            else if (width == 2) { const uint16_t x = uint16_t(v[k]); std::memcpy(dst + 2 * k, &x, 2); }
            else std::memcpy(dst + 4 * k, &v[k], 4);
        }
    });
}

// The shown extent of q for `shown` (per palette index), level 0 by a pass over every
// column of every leaf: the column's intervals level by level, each wildcard's range opened
// at the next level, as a column walk does, without a ray.
std::shared_ptr<QuadStackRenderer::Envelope> buildEnvelope(const QuadStack& q, const QuadStackRenderer::Decoded* decoded,
                                                           std::vector<uint8_t> shown, unsigned threads) {
    using Envelope = QuadStackRenderer::Envelope;
    auto env = std::make_shared<Envelope>();
    env->shown = std::move(shown);
    const Dims dims = q.dims();
    const QuadStackSections& s = q.sections();
    const layout::Node* nodes = s.nodes.data();
    const layout::Interval* iv = s.intervals.data();
    const bool dec = decoded && decoded->heightfields;
    const layout::HeightfieldRecord* hfs = dec ? decoded->heightfields->directory.data() : s.heightfields.data();
    const uint8_t* hdata = dec ? decoded->heightfields->data.data() : s.heightfieldData.data();
    const uint64_t nodeCount = q.nodeCount();
    const std::vector<Rect> rects = q.nodeRects();
    std::vector<uint32_t> parent(size_t(nodeCount), UINT32_MAX);
    std::vector<uint32_t> leaves;
    for (uint64_t n = 0; n < nodeCount; ++n) {
        const uint32_t c = nodes[n].firstChild;
        if (c == 0) {
            leaves.push_back(uint32_t(n));
            continue;
        }
        for (uint32_t i = 0; i < layout::childCount(rects[n]); ++i) parent[c + i] = uint32_t(n);
    }
    // The shown voxels of brick b's column (x, y) in [a, b): from the decoded pool, exactly
    // (indices outside the palette are skipped as the march skips them); without the pool
    // the whole range counts.
    const bool pool = decoded && !decoded->pool.empty();
    auto brickExtent = [&](uint32_t b, const Rect& rect, uint32_t x, uint32_t y, uint32_t a, uint32_t e, uint32_t& lo,
                           uint32_t& hi) {
        const layout::BrickRecord& rec = s.bricks[b];
        const uint32_t z0 = std::max(a, rec.z0), z1 = std::min<uint64_t>(e, uint64_t(rec.z0) + rec.depth);
        if (z0 >= z1) return;
        if (!pool) {
            lo = std::min(lo, z0), hi = std::max(hi, z1);
            return;
        }
        const uint64_t column = decoded->brickAt[b] + (uint64_t(y - rect.y0) * rect.w + (x - rect.x0)) * rec.depth;
        auto index = [&](uint32_t z) {
            const uint64_t at = column + (z - rec.z0);
            if (decoded->indexBytes == 1) return uint32_t(decoded->pool[at]);
            uint32_t v = 0;
            std::memcpy(&v, decoded->pool.data() + decoded->indexBytes * at, decoded->indexBytes);
            return v;
        };
        auto isShown = [&](uint32_t z) {
            const uint32_t i = index(z);
            return i < env->shown.size() && env->shown[i];
        };
        uint32_t z = z0;
        while (z < z1 && !isShown(z)) ++z;
        if (z == z1) return;
        uint32_t top = z1;
        while (top > z && !isShown(top - 1)) --top;
        lo = std::min(lo, z), hi = std::max(hi, top);
    };
    const bool wide = dims.d > 0xFFFFu;
    Envelope::Level l0;
    l0.assign(dims.w, dims.h, wide);
    // Work items: bands of at most kBandRows rows of a leaf (a volume of one leaf is still
    // built on every thread).
    constexpr uint32_t kBandRows = 16;
    struct Item {
        uint32_t leaf, y0, y1;
    };
    std::vector<Item> items;
    for (uint32_t leaf : leaves) {
        const Rect& R = rects[leaf];
        for (uint32_t y = R.y0; y < R.y0 + R.h; y += std::min(kBandRows, R.y0 + R.h - y))
            items.push_back({leaf, y, y + std::min(kBandRows, R.y0 + R.h - y)});
    }
    detail::parallelFor(items.size(), threads, [&](uint64_t item) {
        uint32_t path[kMaxLevels];
        uint32_t D = 0;
        for (uint32_t n = items[item].leaf; n != UINT32_MAX && D < kMaxLevels; n = parent[n]) path[D++] = n;
        std::reverse(path, path + D);
        --D;  // path[0..D]
        const Rect R{rects[path[D]].x0, items[item].y0, rects[path[D]].w, items[item].y1 - items[item].y0};
        struct Frame {
            uint32_t j, a, b;
        };
        Frame st[kMaxLevels];
        for (uint32_t y = R.y0; y < R.y0 + R.h; ++y)
            for (uint32_t x = R.x0; x < R.x0 + R.w; ++x) {
                uint32_t lo = UINT32_MAX, hi = 0;
                int sp = 0;
                st[sp++] = {0, 0, dims.d};
                while (sp > 0) {
                    const Frame f = st[--sp];
                    uint32_t j = f.j;
                    while (j <= D && nodes[path[j]].firstInterval == nodes[path[j] + 1].firstInterval) ++j;
                    if (j > D) continue;
                    uint32_t below = 0;
                    for (uint32_t i = nodes[path[j]].firstInterval; i < nodes[path[j] + 1].firstInterval && below < f.b; ++i) {
                        const uint32_t t = iv[i].top;
                        uint32_t top;
                        if (t & layout::kInlineTop) {
                            top = t & layout::kMaxInlineHeight;
                        } else {
                            const layout::HeightfieldRecord& rec = hfs[t];
                            const Rect& dom = rects[path[rec.depth]];
                            top = heightfieldSample(rec, hdata + rec.offset, dom.w, x - dom.x0, y - dom.y0);
                        }
                        const uint32_t a = std::max(below, f.a), b = std::min(top, f.b);
                        below = std::max(below, top);
                        if (a >= b) continue;
                        const uint32_t attr = iv[i].attr;
                        if (attr == layout::kWildcard) {
                            if (j >= D) continue;  // nothing below resolves it: nothing shown
                            if (sp < int(kMaxLevels)) {
                                st[sp++] = {j + 1, a, b};
                            } else {  // more open wildcards than frames: the whole range counts
                                lo = std::min(lo, a), hi = std::max(hi, b);
                            }
                        } else if (layout::isBrickAttr(attr)) {
                            brickExtent(attr - layout::kBrickAttr, rects[path[j]], x, y, a, b, lo, hi);
                        } else if (attr >= env->shown.size() || env->shown[attr]) {
                            lo = std::min(lo, a), hi = std::max(hi, b);
                        }
                    }
                }
                if (lo < hi) l0.set(size_t(y) * dims.w + x, lo, hi);
            }
    });
    env->levels.push_back(std::move(l0));
    while (env->levels.back().w > 1 || env->levels.back().h > 1) {
        const Envelope::Level& f = env->levels.back();
        Envelope::Level c;
        c.assign((f.w + 1) / 2, (f.h + 1) / 2, wide);
        for (uint32_t y = 0; y < f.h; ++y)
            for (uint32_t x = 0; x < f.w; ++x) {
                const size_t to = size_t(y / 2) * c.w + x / 2;
                const auto [flo, fhi] = f.at(size_t(y) * f.w + x);
                if (flo >= fhi) continue;
                const auto [clo, chi] = c.at(to);
                c.set(to, std::min(clo, flo), std::max(chi, fhi));
            }
        env->levels.push_back(std::move(c));
    }
    return env;
}

}  // namespace

std::shared_ptr<const QuadStackRenderer::Envelope> QuadStackRenderer::envelopeFor(const RenderSettings& s) const {
    const auto palette = mQs->sections().palette;
    std::vector<uint8_t> shown(palette.size());
    for (size_t i = 0; i < palette.size(); ++i) shown[i] = makeTexel(s.tf.lookup(palette[i])).k != 0.0f;
    std::lock_guard<std::mutex> lock(mEnvelopes->mutex);
    if (!mEnvelopes->last || mEnvelopes->last->shown != shown)
        mEnvelopes->last = buildEnvelope(*mQs, mDecoded.get(), std::move(shown), s.threads);
    return mEnvelopes->last;
}

uint64_t QuadStackRenderer::envelopeBytes() const {
    if (!mEnvelopes) return 0;
    std::lock_guard<std::mutex> lock(mEnvelopes->mutex);
    return mEnvelopes->last ? mEnvelopes->last->bytes() : 0;
}

Expected<QuadStackRenderer> QuadStackRenderer::create(const QuadStack& q, const RendererOptions& options) {
    const unsigned threads = options.threads;
    QuadStackRenderer r;
    r.mQs = &q;
    const uint64_t columns = uint64_t(q.dims().w) * q.dims().h;
    // 4 bytes a column (8 from a depth of 2^16), a third more for the pyramid, with margin.
    const uint64_t perColumn = q.dims().d > 0xFFFFu ? 11 : 6;
    if (columns && columns <= options.shownExtentBytes / perColumn) r.mEnvelopes = std::make_shared<EnvelopeCache>();
    if (options.decodedBytes) {
        auto d = std::make_shared<Decoded>();
        QS_ASSIGN_OR_RETURN(d->heightfields, detail::decodeHeightfields(q, options.decodedBytes, threads));
        const uint64_t left = options.decodedBytes - (d->heightfields ? d->heightfields->bytes() : 0);
        decodeBricks(q, left, threads, *d);
        if (d->heightfields || !d->pool.empty()) r.mDecoded = std::move(d);
    }
    if (q.sections().mipmaps.empty()) {
        MipmapOptions o;
        o.threads = threads;
        QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, buildMipmaps(q, o));
        r.mOwnedMips = std::make_shared<const std::vector<uint8_t>>(std::move(bytes));
        r.mMips = *r.mOwnedMips;
    } else {
        QS_RETURN_IF_ERROR(MipmapView::open(q).status().withContext("rendering needs valid mipmaps: "));
        r.mMips = q.sections().mipmaps;
    }
    return r;
}

uint64_t QuadStackRenderer::ownedMipmapBytes() const { return mOwnedMips ? mOwnedMips->size() : 0; }

uint64_t QuadStackRenderer::decodedHeightfieldBytes() const {
    return mDecoded && mDecoded->heightfields ? mDecoded->heightfields->bytes() : 0;
}

uint64_t QuadStackRenderer::decodedBrickBytes() const { return mDecoded ? mDecoded->brickBytes() : 0; }

std::span<const uint8_t> QuadStackRenderer::mipmaps() const { return mMips; }

Status QuadStackRenderer::renderInto(const RenderSettings& s, Image& out) const {
    QS_RETURN_IF_ERROR(checkRenderSettings(s, mQs->dims()));
    const Box clip = clipBoxOf(s, mQs->dims());
    const std::shared_ptr<const Envelope> env = mEnvelopes ? envelopeFor(s) : nullptr;
    const Caster caster(*mQs, mMips, mDecoded.get(), env.get(), s, clip);
    detail::render::renderFrame(s, mQs->dims(), out, [&](const Ray& r, const RayRange& rr, const Box&, auto& sink) {
        caster.cast(r, rr, sink);
    });
    return Status::ok();
}

Expected<Image> QuadStackRenderer::render(const RenderSettings& s) const {
    Image img;
    QS_RETURN_IF_ERROR(renderInto(s, img));
    return img;
}

Expected<Image> renderQuadStack(const QuadStack& q, const RenderSettings& s) {
    QS_ASSIGN_OR_RETURN(QuadStackRenderer r, QuadStackRenderer::create(q, s.threads));
    return r.render(s);
}

}  // namespace qs
