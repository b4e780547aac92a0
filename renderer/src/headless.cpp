// QuadStack GL — a headless context with one ray caster (qs/gl/headless.h).
#include "qs/gl/headless.h"

namespace qs::gl {

Expected<std::unique_ptr<HeadlessRenderer>> HeadlessRenderer::forQuadStack(const QuadStack& q,
                                                                           std::span<const uint8_t> mips) {
    std::unique_ptr<HeadlessRenderer> r(new HeadlessRenderer());
    QS_ASSIGN_OR_RETURN(r->mContext, Context::createHeadless());
    QS_ASSIGN_OR_RETURN(auto caster, QuadStackGl::create(q, mips));
    r->mCaster = std::move(caster);
    return r;
}

Expected<std::unique_ptr<HeadlessRenderer>> HeadlessRenderer::forDense(const VolumeView& volume) {
    std::unique_ptr<HeadlessRenderer> r(new HeadlessRenderer());
    QS_ASSIGN_OR_RETURN(r->mContext, Context::createHeadless());
    QS_ASSIGN_OR_RETURN(auto caster, DenseGl::create(volume));
    r->mCaster = std::move(caster);
    return r;
}

Status HeadlessRenderer::renderFrame(const RenderSettings& s) {
    QS_RETURN_IF_ERROR(mCaster->dispatch(s));
    mCaster->finish();
    return Status::ok();
}

Status HeadlessRenderer::readback(Image& out) { return mCaster->readback(out); }

}  // namespace qs::gl
