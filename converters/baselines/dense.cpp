// Baseline "dense": the voxel grid itself in its native type (u8, u16 or u32).
//
// Its ray caster is the 3D DDA of Amanatides & Woo (1987) over the grid
// (qs::detail::render::voxelDda): every voxel along the ray is visited, without any
// empty-space skipping — the reference the others are compared with.
//
// Payload (after the baseline header, Kind "DENS"): w·h·d values of Attr_Type bytes,
// x fastest, then y, then z, little-endian. Memory = file payload.
#include "baseline_file.h"
#include "baselines.h"
#include "qs/detail/render_kernel.h"

namespace qs::convert::detail {

namespace {

class DenseRepresentation final : public PayloadRepresentation {
public:
    explicit DenseRepresentation(const RepresentationOptions& o) : PayloadRepresentation("dense", kKindDense, o) {}

    bool supportsRandomAccess() const override { return true; }

    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override {
        const Dims& d = dims();
        return loadValue(mPayload.data(), (uint64_t(z) * d.h + y) * d.w + x, mValueBytes);
    }

protected:
    Status doBuild(const VolumeView& v) override {
        try {
            mPayload.assign(v.data(), v.data() + v.byteSize());
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate " + std::to_string(v.byteSize()) + " bytes"};
        }
        mValueBytes = attrBytes(v.type());
        return Status::ok();
    }

    Status adoptPayload(std::span<const uint8_t> payload, const VolumeDesc& desc) override {
        const uint64_t need = desc.dims.voxels() * attrBytes(desc.type);
        if (payload.size() != need)
            return {ErrorCode::kCorrupt, "DENS file: payload is " + std::to_string(payload.size()) + " bytes, " +
                                             std::to_string(desc.dims.w) + "x" + std::to_string(desc.dims.h) + "x" +
                                             std::to_string(desc.dims.d) + " values need " + std::to_string(need)};
        mPayload.assign(payload.begin(), payload.end());
        mValueBytes = attrBytes(desc.type);
        return Status::ok();
    }

    bool supportsRendering() const override { return true; }

    Status doRender(const RenderSettings& s, Image& out) const override {
        using namespace qs::detail::render;
        const Dims& d = dims();
        withValueType(desc().type, [&](auto tv) {
            using T = decltype(tv);
            const ValueTexels texels(s.tf, sizeof(T) <= 2 ? uint32_t(1) << (8 * sizeof(T)) : 0);
            const uint8_t* grid = mPayload.data();
            renderFrame(s, d, out, [&](const Ray& r, const RayRange& rr, const Box& clip, auto& sink) {
                const int64_t b0[3] = {clip.x0, clip.y0, clip.z0}, b1[3] = {clip.x1, clip.y1, clip.z1};
                voxelDda(
                    r, b0, b1, rr.tIn, rr.tOut, sink,
                    [&](int64_t x, int64_t y, int64_t z) {
                        return uint32_t(loadLe<T>(grid + ((uint64_t(z) * d.h + uint64_t(y)) * d.w + uint64_t(x)) * sizeof(T)));
                    },
                    texels);
            });
        });
        return Status::ok();
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        const Dims& d = dims();
        parallelOverZ(box, options().threads, [&](uint32_t zLo, uint32_t zHi) {
            copyBoxPlanes(mPayload.data(), d.w, d.h, 0, mValueBytes, box, zLo, zHi, static_cast<uint8_t*>(out));
        });
        return Status::ok();
    }

private:
    size_t mValueBytes = 1;
};

}  // namespace

std::unique_ptr<Representation> makeDenseRepresentation(const RepresentationOptions& options) {
    return std::make_unique<DenseRepresentation>(options);
}

}  // namespace qs::convert::detail
