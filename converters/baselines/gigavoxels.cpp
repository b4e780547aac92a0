// Baseline "gigavoxels": a GigaVoxels-style sparse voxel octree (Crassin et al. 2009; the
// paper's Table 1 row "GigaVoxels (Octree)", run there with its default brick size 8³).
//
// GigaVoxels keeps two pools: a node pool of node tiles (the 2 × 2 × 2 children of a node,
// allocated together, so that a node needs one child address) and a brick pool of
// fixed-size voxel bricks. Every node is two 32-bit words, a child address and a data
// address; a node is subdivided until its side is the brick side, and a node whose
// voxels all hold one value is a constant leaf (GigaVoxels' uniform/empty nodes) at any
// level. Here bricks are 8³ voxels of the volume's own type, stored verbatim, x fastest
// — no palette, no bit packing: the brick pool is what a GPU samples as a 3D texture.
// Not modelled (they serve filtering and out-of-core streaming, which these nearest-
// neighbour ray casters do not do): the one-voxel brick borders for trilinear filtering,
// the mip-map bricks of inner nodes, and the fixed-size preallocated pools of the
// GigaVoxels library (the paper's 459 MB for every dataset); memory is what the octree holds.
//
// The root is the cube of side 8 · 2^Levels >= max(w, h, d) at the origin; voxels outside
// the volume are "don't care" (they never make a node non-constant; they are 0 in a brick).
//
//   node word 0  bits 31..30  tag: 0 constant, 1 inner, 2 brick
//                bits 29..0   inner: index of its child tile in Tiles; else zero
//   node word 1               constant: the value; brick: the brick's index in Bricks;
//                             inner: zero
//   a tile is 8 nodes in octant order x + 2y + 4z (bit set = upper half)
//
// Tiles are written in post-order (a node's tile before its parent's); the root node is
// in the header. Payload (after the baseline header, Kind "GVOX"):
//
//   offset size                          field
//   0      1                             Levels        root side = 8 · 2^Levels
//   1      7                             Reserved      zero
//   8      4                             Root_Word0
//   12     4                             Root_Word1
//   16     8                             Tile_Count
//   24     8                             Brick_Count
//   32     Tile_Count × 64               Tiles
//   ..     Brick_Count × 512 × Attr_Type  Bricks
//   ..     zero padding to a multiple of 8
//
// Memory = file payload.
//
// Ray casting (qs/render.h): the traversal of the octree baseline (a path of cubes from the
// root; a constant node is one run piece from the ray's entry to its exit; after a leaf, up
// to the first cube that still holds the ray and down again), with the voxel DDA inside a
// brick: GigaVoxels' octree descent plus brick marching, at the resolution of the data.
#include <algorithm>

#include "baseline_file.h"
#include "baselines.h"
#include "qs/detail/bytes.h"
#include "qs/detail/render_kernel.h"

namespace qs::convert::detail {

namespace {

constexpr uint32_t kTagConst = 0, kTagInner = 1, kTagBrick = 2;
constexpr uint32_t kPayloadMask = (1u << 30) - 1;
constexpr uint32_t kBrickShift = 3;  // bricks of side 8
constexpr uint32_t kBrickSide = 1u << kBrickShift;
constexpr uint32_t kBrickVoxels = kBrickSide * kBrickSide * kBrickSide;
constexpr uint64_t kHeaderBytes = 32;
constexpr uint64_t kTileBytes = 64;

inline uint32_t tagOf(uint32_t w) { return w >> 30; }
inline uint32_t payloadOf(uint32_t w) { return w & kPayloadMask; }

uint32_t levelsFor(const Dims& d) {
    const uint64_t m = std::max({d.w, d.h, d.d});
    uint32_t levels = 0;
    while ((uint64_t(kBrickSide) << levels) < m) ++levels;
    return levels;
}

uint64_t payloadBytes(uint64_t tiles, uint64_t bricks, size_t valueBytes) {
    return (kHeaderBytes + tiles * kTileBytes + bricks * kBrickVoxels * valueBytes + 7) & ~uint64_t(7);
}

struct Node {
    uint32_t w0 = 0, w1 = 0;
    bool outside = false;  // entirely outside the volume
};

class GigaVoxelsRepresentation final : public PayloadRepresentation {
public:
    explicit GigaVoxelsRepresentation(const RepresentationOptions& o)
        : PayloadRepresentation("gigavoxels", kKindGigaVoxels, o) {}

    bool supportsRandomAccess() const override { return true; }

    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override {
        uint32_t w0 = mRoot0, w1 = mRoot1, s = mLevels + kBrickShift;
        while (tagOf(w0) == kTagInner) {
            --s;
            const uint32_t o = ((x >> s) & 1) | ((y >> s) & 1) << 1 | ((z >> s) & 1) << 2;
            const uint8_t* n = mTiles + (uint64_t(payloadOf(w0)) * 8 + o) * 8;
            w0 = loadLe<uint32_t>(n), w1 = loadLe<uint32_t>(n + 4);
        }
        if (tagOf(w0) == kTagConst) return w1;
        return loadValue(mBricks, uint64_t(w1) * kBrickVoxels + (((z & 7) << 3 | (y & 7)) << 3 | (x & 7)), mValueBytes);
    }

    bool supportsRendering() const override { return true; }

protected:
    Status doBuild(const VolumeView& v) override {
        std::vector<uint8_t> payload;
        QS_RETURN_IF_ERROR(build(v, payload));
        adopt(std::move(payload), attrBytes(v.type()));
        return Status::ok();
    }

    Status adoptPayload(std::span<const uint8_t> payload, const VolumeDesc& desc) override {
        QS_RETURN_IF_ERROR(validate(payload, desc));
        adopt(std::vector<uint8_t>(payload.begin(), payload.end()), attrBytes(desc.type));
        return Status::ok();
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        parallelOverZ(box, options().threads, [&](uint32_t zLo, uint32_t zHi) {
            Box clip = box;
            clip.z0 = zLo, clip.z1 = zHi;
            fill(mRoot0, mRoot1, 0, 0, 0, mLevels + kBrickShift, clip, box, static_cast<uint8_t*>(out));
        });
        return Status::ok();
    }

    Status doRender(const RenderSettings& s, Image& out) const override {
        using namespace qs::detail::render;
        const ValueTexels texels(s.tf, mValueBytes <= 2 ? uint32_t(1) << (8 * mValueBytes) : 0);
        renderFrame(s, dims(), out, [&](const Ray& r, const RayRange& rr, const Box& clip, auto& sink) {
            cast(r, rr, clip, texels, sink);
        });
        return Status::ok();
    }

private:
    // --- Build ---------------------------------------------------------------------------
    Status build(const VolumeView& v, std::vector<uint8_t>& payload) const {
        const Dims& d = v.dims();
        const size_t vb = attrBytes(v.type());
        const uint32_t levels = levelsFor(d);
        const uint64_t nx = (d.w + kBrickSide - 1) / kBrickSide, ny = (d.h + kBrickSide - 1) / kBrickSide,
                       nz = (d.d + kBrickSide - 1) / kBrickSide;
        const uint64_t cells = nx * ny * nz;
        // Per brick cell: constant (and its value) or not, in parallel.
        std::vector<uint8_t> mixed(cells, 0);
        std::vector<uint32_t> value(cells, 0);
        qs::detail::parallelFor(cells, options().threads, [&](uint64_t c) {
            const uint64_t bx = c % nx, by = (c / nx) % ny, bz = c / (nx * ny);
            const uint64_t x1 = std::min<uint64_t>(d.w, (bx + 1) * kBrickSide), y1 = std::min<uint64_t>(d.h, (by + 1) * kBrickSide),
                           z1 = std::min<uint64_t>(d.d, (bz + 1) * kBrickSide);
            const uint32_t first = loadValue(v.data(), (bz * kBrickSide * d.h + by * kBrickSide) * d.w + bx * kBrickSide, vb);
            bool same = true;
            for (uint64_t z = bz * kBrickSide; z < z1 && same; ++z)
                for (uint64_t y = by * kBrickSide; y < y1 && same; ++y)
                    for (uint64_t x = bx * kBrickSide; x < x1; ++x)
                        if (loadValue(v.data(), (z * d.h + y) * d.w + x, vb) != first) {
                            same = false;
                            break;
                        }
            mixed[c] = !same;
            value[c] = first;
        });
        // Brick indices in cell order (deterministic), then the tree over the cells.
        std::vector<uint32_t> brickOf(cells, 0);
        uint64_t bricks = 0;
        for (uint64_t c = 0; c < cells; ++c)
            if (mixed[c]) brickOf[c] = uint32_t(bricks++);
        if (bricks > UINT32_MAX) return {ErrorCode::kLimitExceeded, "more than 2^32 bricks"};
        std::vector<uint32_t> tiles;  // 16 words per tile
        bool overflow = false;
        auto node = [&](auto&& self, uint64_t bx, uint64_t by, uint64_t bz, uint32_t level) -> Node {
            if (bx >= nx || by >= ny || bz >= nz) return {0, 0, true};
            if (level == 0) {
                const uint64_t c = (bz * ny + by) * nx + bx;
                return mixed[c] ? Node{kTagBrick << 30, brickOf[c], false} : Node{kTagConst << 30, value[c], false};
            }
            const uint64_t h = uint64_t(1) << (level - 1);
            Node ch[8];
            for (uint32_t o = 0; o < 8; ++o)
                ch[o] = self(self, bx + (o & 1) * h, by + ((o >> 1) & 1) * h, bz + (o >> 2) * h, level - 1);
            int first = -1;
            bool uniform = true;
            for (int o = 0; o < 8; ++o) {
                if (ch[o].outside) continue;
                if (first < 0) first = o;
                uniform = uniform && tagOf(ch[o].w0) == kTagConst && ch[o].w1 == ch[first].w1;
            }
            if (uniform) return ch[first];
            const uint64_t tile = tiles.size() / 16;
            if (tile > kPayloadMask) {
                overflow = true;
                return {};
            }
            for (const Node& c : ch) {
                tiles.push_back(c.outside ? kTagConst << 30 : c.w0);
                tiles.push_back(c.outside ? 0 : c.w1);
            }
            return {kTagInner << 30 | uint32_t(tile), 0, false};
        };
        const Node root = node(node, 0, 0, 0, levels);
        if (overflow) return {ErrorCode::kLimitExceeded, "more than 2^30 node tiles"};
        const uint64_t tileCount = tiles.size() / 16;
        const uint64_t total = payloadBytes(tileCount, bricks, vb);
        try {
            payload.assign(size_t(total), 0);
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate " + std::to_string(total) + " bytes for the octree"};
        }
        uint8_t* p = payload.data();
        p[0] = uint8_t(levels);
        storeLe<uint32_t>(p + 8, root.w0);
        storeLe<uint32_t>(p + 12, root.w1);
        storeLe<uint64_t>(p + 16, tileCount);
        storeLe<uint64_t>(p + 24, bricks);
        std::memcpy(p + kHeaderBytes, tiles.data(), tiles.size() * 4);
        uint8_t* pool = p + kHeaderBytes + tileCount * kTileBytes;
        qs::detail::parallelFor(cells, options().threads, [&](uint64_t c) {
            if (!mixed[c]) return;
            const uint64_t bx = c % nx, by = (c / nx) % ny, bz = c / (nx * ny);
            uint8_t* brick = pool + uint64_t(brickOf[c]) * kBrickVoxels * vb;
            for (uint64_t lz = 0; lz < kBrickSide; ++lz)
                for (uint64_t ly = 0; ly < kBrickSide; ++ly) {
                    const uint64_t z = bz * kBrickSide + lz, y = by * kBrickSide + ly, x0 = bx * kBrickSide;
                    if (z >= d.d || y >= d.h) continue;
                    const uint64_t n = std::min<uint64_t>(kBrickSide, d.w - x0);
                    std::memcpy(brick + ((lz * kBrickSide + ly) * kBrickSide) * vb, v.data() + ((z * d.h + y) * d.w + x0) * vb,
                                n * vb);
                }
        });
        return Status::ok();
    }

    // --- Queries -------------------------------------------------------------------------
    const uint8_t* tileNode(uint32_t tile, uint32_t o) const { return mTiles + (uint64_t(tile) * 8 + o) * 8; }

    // Writes the part of node (w0, w1) (cube at (x0, y0, z0), side 2^shift) inside `clip`
    // into `out`, laid out as `box`.
    void fill(uint32_t w0, uint32_t w1, uint64_t x0, uint64_t y0, uint64_t z0, uint32_t shift, const Box& clip,
              const Box& box, uint8_t* out) const {
        const uint64_t side = uint64_t(1) << shift;
        const uint64_t ax = std::max<uint64_t>(x0, clip.x0), bx = std::min<uint64_t>(x0 + side, clip.x1);
        const uint64_t ay = std::max<uint64_t>(y0, clip.y0), by = std::min<uint64_t>(y0 + side, clip.y1);
        const uint64_t az = std::max<uint64_t>(z0, clip.z0), bz = std::min<uint64_t>(z0 + side, clip.z1);
        if (ax >= bx || ay >= by || az >= bz) return;
        const uint64_t bw = box.x1 - box.x0, bh = box.y1 - box.y0;
        const size_t vb = mValueBytes;
        auto at = [&](uint64_t x, uint64_t y, uint64_t z) {
            return out + (((z - box.z0) * bh + (y - box.y0)) * bw + (x - box.x0)) * vb;
        };
        const uint32_t tag = tagOf(w0);
        if (tag == kTagConst) {
            for (uint64_t z = az; z < bz; ++z)
                for (uint64_t y = ay; y < by; ++y) {
                    uint8_t* row = at(ax, y, z);
                    for (uint64_t i = 0; i < bx - ax; ++i) {
                        if (vb == 1) row[i] = uint8_t(w1);
                        else if (vb == 2) storeLe<uint16_t>(row + 2 * i, uint16_t(w1));
                        else storeLe<uint32_t>(row + 4 * i, w1);
                    }
                }
            return;
        }
        if (tag == kTagBrick) {
            const uint8_t* brick = mBricks + uint64_t(w1) * kBrickVoxels * vb;
            for (uint64_t z = az; z < bz; ++z)
                for (uint64_t y = ay; y < by; ++y)
                    std::memcpy(at(ax, y, z), brick + (((z - z0) * kBrickSide + (y - y0)) * kBrickSide + (ax - x0)) * vb,
                                (bx - ax) * vb);
            return;
        }
        const uint32_t h = shift - 1;
        for (uint32_t o = 0; o < 8; ++o) {
            const uint8_t* n = tileNode(payloadOf(w0), o);
            fill(loadLe<uint32_t>(n), loadLe<uint32_t>(n + 4), x0 + (uint64_t(o & 1) << h), y0 + (uint64_t((o >> 1) & 1) << h),
                 z0 + (uint64_t(o >> 2) << h), h, clip, box, out);
        }
    }

    // --- Ray casting ---------------------------------------------------------------------
    template <typename Sink>
    void cast(const qs::detail::render::Ray& r, const qs::detail::render::RayRange& rr, const Box& clip,
              const qs::detail::render::ValueTexels& texels, Sink& sink) const {
        using namespace qs::detail::render;
        struct Level {
            uint32_t w0, w1;
            int64_t org[3];  // cube origin; side 2^(rootShift - depth)
        };
        const uint32_t rootShift = mLevels + kBrickShift;
        Level lv[34];
        int k = 0;
        lv[0] = {mRoot0, mRoot1, {0, 0, 0}};
        const int64_t c0[3] = {clip.x0, clip.y0, clip.z0}, c1[3] = {clip.x1, clip.y1, clip.z1};
        float t = rr.tIn;
        auto inside = [&](int level) {
            const int64_t side = int64_t(1) << (rootShift - uint32_t(level));
            for (int a = 0; a < 3; ++a)
                if (!insideAfter(r, a, lv[level].org[a], lv[level].org[a] + side, t)) return false;
            return true;
        };
        for (;;) {
            const Level& L = lv[k];
            const uint32_t shift = rootShift - uint32_t(k), tag = tagOf(L.w0);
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
                const uint8_t* n = tileNode(payloadOf(L.w0), o);
                c.w0 = loadLe<uint32_t>(n), c.w1 = loadLe<uint32_t>(n + 4);
                ++k;
                continue;
            }
            const int64_t side = int64_t(1) << shift;
            float tExit = rr.tOut;
            for (int a = 0; a < 3; ++a) tExit = std::min(tExit, rangeExit(r, a, L.org[a], L.org[a] + side));
            if (tag == kTagConst) {
                if (sink.add(L.w1, texels(L.w1), t, tExit, [&] {
                        return voxelEntryAxis(r, slabAfter(r, 0, t), slabAfter(r, 1, t), slabAfter(r, 2, t), t);
                    }))
                    return;
            } else {
                int64_t b0[3], b1[3];
                for (int a = 0; a < 3; ++a) b0[a] = std::max(L.org[a], c0[a]), b1[a] = std::min(L.org[a] + side, c1[a]);
                const uint8_t* brick = mBricks + uint64_t(L.w1) * kBrickVoxels * mValueBytes;
                const bool finished = voxelDda(
                    r, b0, b1, t, tExit, sink,
                    [&](int64_t x, int64_t y, int64_t z) {
                        const uint64_t lx = uint64_t(x - L.org[0]), ly = uint64_t(y - L.org[1]), lz = uint64_t(z - L.org[2]);
                        return loadValue(brick, (lz * kBrickSide + ly) * kBrickSide + lx, mValueBytes);
                    },
                    texels);
                if (finished) return;
            }
            t = tExit;
            if (!(t < rr.tOut)) return;
            while (k > 0 && !inside(k)) --k;
        }
    }

    // --- Validation ----------------------------------------------------------------------
    static Status validate(std::span<const uint8_t> payload, const VolumeDesc& desc) {
        auto bad = [](const std::string& m) { return Status(ErrorCode::kCorrupt, "GVOX payload: " + m); };
        if (payload.size() < kHeaderBytes)
            return Status(ErrorCode::kTruncated, "GVOX payload: " + std::to_string(payload.size()) +
                                                     " bytes, shorter than its 32-byte header");
        const uint8_t* p = payload.data();
        const uint32_t levels = p[0];
        for (int i = 1; i < 8; ++i)
            if (p[i]) return bad("reserved bytes are not zero");
        if (levels != levelsFor(desc.dims))
            return bad("Levels " + std::to_string(levels) + " is not " + std::to_string(levelsFor(desc.dims)) +
                       " for the volume's dims");
        const uint64_t tiles = loadLe<uint64_t>(p + 16), bricks = loadLe<uint64_t>(p + 24);
        const size_t vb = attrBytes(desc.type);
        if (tiles > kPayloadMask + uint64_t(1) || bricks > UINT32_MAX + uint64_t(1) ||
            payload.size() != payloadBytes(tiles, bricks, vb))
            return bad("payload is " + std::to_string(payload.size()) + " bytes, " + std::to_string(tiles) +
                       " tiles and " + std::to_string(bricks) + " bricks need " +
                       std::to_string(payloadBytes(std::min<uint64_t>(tiles, 1u << 30), std::min<uint64_t>(bricks, 1ull << 32), vb)));
        const uint8_t* tp = p + kHeaderBytes;
        // Walk the tree: every tile reached once, bricks only at the brick level, inner
        // nodes only above it, constants within the attribute type.
        std::vector<uint8_t> seen(size_t(tiles), 0);
        struct Item {
            uint32_t w0, w1, level;
        };
        std::vector<Item> stack{{loadLe<uint32_t>(p + 8), loadLe<uint32_t>(p + 12), levels}};
        uint64_t reached = 0;
        while (!stack.empty()) {
            const Item it = stack.back();
            stack.pop_back();
            const uint32_t tag = tagOf(it.w0);
            if (tag == kTagConst) {
                if (payloadOf(it.w0) || it.w1 > attrMaxValue(desc.type))
                    return bad("constant node with value " + std::to_string(it.w1) + " is invalid");
            } else if (tag == kTagBrick) {
                if (payloadOf(it.w0) || it.level != 0 || it.w1 >= bricks)
                    return bad("brick node " + std::to_string(it.w1) + " at level " + std::to_string(it.level) + " is invalid");
            } else if (tag == kTagInner) {
                const uint32_t tile = payloadOf(it.w0);
                if (it.level == 0 || it.w1 || tile >= tiles || seen[tile])
                    return bad("inner node with child tile " + std::to_string(tile) + " is invalid or shared");
                seen[tile] = 1;
                ++reached;
                for (uint32_t o = 0; o < 8; ++o) {
                    const uint8_t* n = tp + (uint64_t(tile) * 8 + o) * 8;
                    stack.push_back({loadLe<uint32_t>(n), loadLe<uint32_t>(n + 4), it.level - 1});
                }
            } else {
                return bad("node word with tag 3");
            }
        }
        if (reached != tiles) return bad(std::to_string(tiles - reached) + " tiles are not reached from the root");
        return Status::ok();
    }

    void adopt(std::vector<uint8_t> payload, size_t valueBytes) {
        mPayload = std::move(payload);
        const uint8_t* p = mPayload.data();
        mLevels = p[0];
        mRoot0 = loadLe<uint32_t>(p + 8);
        mRoot1 = loadLe<uint32_t>(p + 12);
        mTiles = p + kHeaderBytes;
        mBricks = mTiles + loadLe<uint64_t>(p + 16) * kTileBytes;
        mValueBytes = valueBytes;
    }

    uint32_t mLevels = 0, mRoot0 = 0, mRoot1 = 0;
    size_t mValueBytes = 1;
    const uint8_t* mTiles = nullptr;
    const uint8_t* mBricks = nullptr;
};

}  // namespace

std::unique_ptr<Representation> makeGigaVoxelsRepresentation(const RepresentationOptions& options) {
    return std::make_unique<GigaVoxelsRepresentation>(options);
}

}  // namespace qs::convert::detail
