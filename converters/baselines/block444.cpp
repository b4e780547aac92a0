// Baseline "block444": the 4×4×4 block codec (Guthe & Goesele 2016 as described in the
// QuadStack paper §7.2) over the whole volume: the payload is one brick of libqs's brick
// codec (qs/detail/brick_codec.h, format-spec/codec-brick.md), whose values are the
// volume's values, always in the codec's block layout (Layout 0). A brick interval of a .qs
// file (format 1.1) uses the same codec, and also its packed and dictionary layouts.
//
// Payload (after the baseline header, Kind "B444"); arrays start at multiples of 8:
//
//   offset size                              field
//   0      8                                 Num_Blocks     ceil(w/4)·ceil(h/4)·ceil(d/4)
//   8      1                                 Offset_Bytes   4 when Block_Data_Size < 2^32,
//                                                           else 8
//   9      1                                 Layout         0 (the brick codec's block
//                                                           layout, the only one here)
//   10     6                                 Reserved       zero
//   16     Num_Blocks                        Headers        one byte per block
//   pad    (ceil(Num_Blocks/16) + 1) × Offset_Bytes
//                                            Group_Offsets  offset in Block_Data of each
//                                                           group's first block; the last
//                                                           entry is Block_Data_Size
//   pad    Block_Data_Size + 8               Block_Data     payloads in block order, then
//                                                           8 zero bytes
//   zero padding to a multiple of 8
//
// Memory = file payload.
//
// Ray casting (qs/render.h): a DDA over the 4 × 4 × 4 blocks (crossings of the planes at
// multiples of 4); a constant block is one run piece, any other block is decoded once per
// ray visit and walked with the voxel DDA.
#include "qs/detail/brick_codec.h"

#include <algorithm>
#include <cmath>

#include "baseline_file.h"
#include "baselines.h"
#include "qs/detail/bytes.h"
#include "qs/detail/render_kernel.h"

namespace qs::convert::detail {

namespace {

using namespace qs::detail::brick;

BrickDims brickDims(const Dims& d) { return {d.w, d.h, d.d}; }

class Block444Representation final : public PayloadRepresentation {
public:
    explicit Block444Representation(const RepresentationOptions& o) : PayloadRepresentation("block444", kKindBlock444, o) {}

    bool supportsRandomAccess() const override { return true; }

    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override {
        return mView.sample(x, y, z);
    }

    bool supportsRendering() const override { return true; }

protected:
    Status doBuild(const VolumeView& v) override {
        return withValueType(v.type(), [&](auto t) { return buildTyped<decltype(t)>(v); });
    }

    Status doRender(const RenderSettings& s, Image& out) const override {
        using namespace qs::detail::render;
        const ValueTexels texels(s.tf, mType == AttrType::kU32 ? 0 : uint32_t(1) << (8 * attrBytes(mType)));
        renderFrame(s, dims(), out, [&](const Ray& r, const RayRange& rr, const Box& clip, auto& sink) {
            cast(r, rr, clip, texels, sink);
        });
        return Status::ok();
    }

    Status adoptPayload(std::span<const uint8_t> payload, const VolumeDesc& desc) override {
        QS_RETURN_IF_ERROR(checkBrick(payload, brickDims(desc.dims), desc.type, "B444 payload"));
        if (payload[9] != uint8_t(PayloadLayout::kBlocks))
            return {ErrorCode::kCorrupt, "B444 payload, offset 9: Layout " + std::to_string(payload[9]) +
                                             " is not 0 (block444 stores the block layout)"};
        adopt(std::vector<uint8_t>(payload.begin(), payload.end()), desc.dims, desc.type);
        return Status::ok();
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        withValueType(desc().type, [&](auto t) {
            using T = decltype(t);
            T* o = static_cast<T*>(out);
            const uint64_t bw = box.x1 - box.x0, bh = box.y1 - box.y0;
            const uint32_t bz0 = box.z0 / 4, bz1 = (box.z1 + 3) / 4;
            qs::detail::parallelFor(bz1 - bz0, options().threads, [&](uint64_t i) {
                const uint32_t bz = bz0 + uint32_t(i);
                uint32_t v[kBlockVoxels];
                for (uint32_t by = box.y0 / 4; by < (box.y1 + 3) / 4; ++by)
                    for (uint32_t bx = box.x0 / 4; bx < (box.x1 + 3) / 4; ++bx) {
                        mView.decode(mView.blockIndex(bx, by, bz), v);
                        const uint32_t x0 = std::max(box.x0, 4 * bx), x1 = std::min(box.x1, 4 * bx + 4);
                        const uint32_t y0 = std::max(box.y0, 4 * by), y1 = std::min(box.y1, 4 * by + 4);
                        const uint32_t z0 = std::max(box.z0, 4 * bz), z1 = std::min(box.z1, 4 * bz + 4);
                        for (uint32_t z = z0; z < z1; ++z)
                            for (uint32_t y = y0; y < y1; ++y)
                                for (uint32_t x = x0; x < x1; ++x)
                                    o[(uint64_t(z - box.z0) * bh + (y - box.y0)) * bw + (x - box.x0)] =
                                        T(v[(x & 3) | (y & 3) << 2 | (z & 3) << 4]);
                    }
            });
        });
        return Status::ok();
    }

private:
    template <typename Sink>
    void cast(const qs::detail::render::Ray& r, const qs::detail::render::RayRange& rr, const Box& clip,
              const qs::detail::render::ValueTexels& texels, Sink& sink) const {
        using namespace qs::detail::render;
        const int64_t c0[3] = {clip.x0, clip.y0, clip.z0}, c1[3] = {clip.x1, clip.y1, clip.z1};
        int64_t b[3], blo[3], bhi[3];
        float next[3];
        for (int a = 0; a < 3; ++a) {
            blo[a] = c0[a] >> 2, bhi[a] = ((c1[a] - 1) >> 2) + 1;
            b[a] = std::clamp(slabAfter(r, a, rr.tIn), c0[a], c1[a] - 1) >> 2;
            next[a] = planeT(r, a, 4 * (b[a] + (r.pos[a] ? 1 : 0)));
        }
        uint32_t vals[kBlockVoxels];
        float t = rr.tIn;
        for (;;) {
            const float te = std::min(std::min(next[0], next[1]), std::min(next[2], rr.tOut));
            if (te > t) {
                const uint64_t bi = mView.blockIndex(uint32_t(b[0]), uint32_t(b[1]), uint32_t(b[2]));
                const uint8_t header = mView.header(bi);
                if (modeOf(header) == Mode::kConstant) {
                    const uint32_t v = sampleBlock(header, mView.blockData(bi), mType, 0);
                    if (sink.add(v, texels(v), t, te, [&] {
                            return voxelEntryAxis(r, slabAfter(r, 0, t), slabAfter(r, 1, t), slabAfter(r, 2, t), t);
                        }))
                        return;
                } else {
                    mView.decode(bi, vals);
                    int64_t v0[3], v1[3];
                    for (int a = 0; a < 3; ++a) v0[a] = std::max(4 * b[a], c0[a]), v1[a] = std::min(4 * b[a] + 4, c1[a]);
                    const bool finished = voxelDda(
                        r, v0, v1, t, te, sink,
                        [&](int64_t x, int64_t y, int64_t z) { return vals[(x & 3) | (y & 3) << 2 | (z & 3) << 4]; }, texels);
                    if (finished) return;
                }
            }
            if (te >= rr.tOut) return;
            const int a = next[0] == te ? 0 : next[1] == te ? 1 : 2;
            b[a] += r.pos[a] ? 1 : -1;
            if (b[a] < blo[a] || b[a] >= bhi[a]) return;
            next[a] = planeT(r, a, 4 * (b[a] + (r.pos[a] ? 1 : 0)));
            t = te;
        }
    }

    template <typename T>
    Status buildTyped(const VolumeView& v) {
        const Dims& d = v.dims();
        std::vector<uint8_t> payload;
        QS_RETURN_IF_ERROR(encodeBrick(
            brickDims(d), v.type(),
            [&](uint32_t bx, uint32_t by, uint32_t bz, uint32_t (&vals)[kBlockVoxels]) {
                for (uint32_t lz = 0; lz < 4; ++lz)
                    for (uint32_t ly = 0; ly < 4; ++ly) {
                        const uint64_t z = std::min(4 * bz + lz, d.d - 1), y = std::min(4 * by + ly, d.h - 1);
                        const uint8_t* row = v.data() + (z * d.h + y) * d.w * sizeof(T);
                        for (uint32_t lx = 0; lx < 4; ++lx)
                            vals[lx + 4 * ly + 16 * lz] = loadLe<T>(row + std::min(4 * bx + lx, d.w - 1) * sizeof(T));
                    }
            },
            options().threads, payload, kBlocksOnly));
        adopt(std::move(payload), d, v.type());
        return Status::ok();
    }

    void adopt(std::vector<uint8_t> payload, const Dims& d, AttrType type) {
        mPayload = std::move(payload);
        mView = BrickView(mPayload.data(), brickDims(d), type);
        mType = type;
    }

    BrickView mView;
    AttrType mType = AttrType::kU8;
};
}  // namespace

std::unique_ptr<Representation> makeBlock444Representation(const RepresentationOptions& options) {
    return std::make_unique<Block444Representation>(options);
}

}  // namespace qs::convert::detail
