// Representation "quadstack": libqs itself (paper §5) behind the common interface, so the
// benchmark measures it exactly like the baselines. Memory = the core sections (tree,
// gstacks, heightfield directory and data, palette) plus optional mipmaps; file = .qs.
#include "baselines.h"
#include "qs/io.h"

namespace qs::convert::detail {

namespace {

class QuadStackRepresentation final : public Representation {
public:
    explicit QuadStackRepresentation(const RepresentationOptions& o) : Representation("quadstack", o) {}

    uint64_t memoryBytes() const override { return mQs.coreBytes() + mQs.sections().mipmaps.size(); }
    Expected<std::vector<uint8_t>> serialize() const override { return qs::serialize(mQs); }
    bool supportsRandomAccess() const override { return true; }
    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override { return mQs.sampleUnchecked(x, y, z); }

protected:
    Status doBuild(const VolumeView& v) override {
        BuildOptions o = options().quadstack;
        o.threads = options().threads;
        QS_ASSIGN_OR_RETURN(mQs, buildQuadStack(v, o));
        return Status::ok();
    }

    Status doLoad(std::span<const uint8_t> bytes, VolumeDesc& desc) override {
        QS_ASSIGN_OR_RETURN(QuadStack q, readMemory(bytes));
        desc = q.desc();
        mQs = std::move(q);
        return Status::ok();
    }

    Status doLoadFile(const std::string& path, VolumeDesc& desc) override {
        QS_ASSIGN_OR_RETURN(QuadStack q, readFile(path));
        desc = q.desc();
        mQs = std::move(q);
        return Status::ok();
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        return mQs.decodeBoxInto(box, out, size_t(box.dims().voxels() * attrBytes(mQs.type())), options().threads);
    }

private:
    QuadStack mQs;
};

}  // namespace

std::unique_ptr<Representation> makeQuadStackRepresentation(const RepresentationOptions& options) {
    return std::make_unique<QuadStackRepresentation>(options);
}

}  // namespace qs::convert::detail
