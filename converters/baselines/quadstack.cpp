// Representation "quadstack": libqs itself (paper §5) behind the common interface, so the
// benchmark measures it exactly like the baselines. Memory = the core sections (tree,
// gstacks, heightfield directory and data, palette) plus optional mipmaps; file = .qs, in
// compact storage by default (as `qs convert` writes it: loading decodes it).
// Rendering is libqs's QuadStackRenderer on the sections in place; it is created on the
// first render() (building mipmaps when the QuadStack has none).
#include <mutex>

#include "baselines.h"
#include "qs/io.h"
#include "qs/render.h"

namespace qs::convert::detail {

namespace {

class QuadStackRepresentation final : public Representation {
public:
    explicit QuadStackRepresentation(const RepresentationOptions& o) : Representation("quadstack", o) {}

    uint64_t memoryBytes() const override { return mQs.coreBytes() + mQs.sections().mipmaps.size(); }
    Expected<std::vector<uint8_t>> serialize() const override {
        WriteOptions wo;
        wo.storage = options().quadstackStorage;
        wo.threads = options().threads;
        return qs::serialize(mQs, wo);
    }
    bool supportsRandomAccess() const override { return true; }
    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override { return mQs.sampleUnchecked(x, y, z); }
    bool supportsRendering() const override { return true; }
    uint64_t renderMemoryBytes() const override {
        std::lock_guard<std::mutex> lock(mRendererMutex);
        return memoryBytes() + (mRenderer ? mRenderer->ownedBytes() : 0);
    }

protected:
    Status doBuild(const VolumeView& v) override {
        BuildOptions o = options().quadstack;
        o.threads = options().threads;
        QS_ASSIGN_OR_RETURN(QuadStack q, buildQuadStack(v, o));
        adopt(std::move(q));
        return Status::ok();
    }

    Status doLoad(std::span<const uint8_t> bytes, VolumeDesc& desc) override {
        QS_ASSIGN_OR_RETURN(QuadStack q, readMemory(bytes));
        desc = q.desc();
        adopt(std::move(q));
        return Status::ok();
    }

    Status doLoadFile(const std::string& path, VolumeDesc& desc) override {
        QS_ASSIGN_OR_RETURN(QuadStack q, readFile(path));
        desc = q.desc();
        adopt(std::move(q));
        return Status::ok();
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        return mQs.decodeBoxInto(box, out, size_t(box.dims().voxels() * attrBytes(mQs.type())), options().threads);
    }

    Status doRender(const RenderSettings& s, Image& out) const override {
        const QuadStackRenderer* r = nullptr;
        {
            std::lock_guard<std::mutex> lock(mRendererMutex);
            if (!mRenderer) {
                RendererOptions ro = options().quadstackRenderer;
                ro.threads = options().threads;
                QS_ASSIGN_OR_RETURN(QuadStackRenderer created, QuadStackRenderer::create(mQs, ro));
                mRenderer = std::make_unique<QuadStackRenderer>(std::move(created));
            }
            r = mRenderer.get();
        }
        return r->renderInto(s, out);
    }

private:
    void adopt(QuadStack q) {
        std::lock_guard<std::mutex> lock(mRendererMutex);
        mRenderer.reset();  // it views the QuadStack being replaced
        mQs = std::move(q);
    }

    QuadStack mQs;
    mutable std::mutex mRendererMutex;
    mutable std::unique_ptr<QuadStackRenderer> mRenderer;
};

}  // namespace

std::unique_ptr<Representation> makeQuadStackRepresentation(const RepresentationOptions& options) {
    return std::make_unique<QuadStackRepresentation>(options);
}

}  // namespace qs::convert::detail
