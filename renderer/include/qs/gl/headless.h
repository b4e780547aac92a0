// QuadStack GL — one headless GL context with one ray caster, for `qs render --backend gl`
// and the benchmarks: frames rendered into textures, timed to completion, read back.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "qs/gl/context.h"
#include "qs/gl/raycaster.h"

namespace qs::gl {

class HeadlessRenderer {
public:
    // A context (Context::createHeadless) and the QuadStack ray caster on q's sections and
    // `mips`; q's sections are copied to the GPU.
    static Expected<std::unique_ptr<HeadlessRenderer>> forQuadStack(const QuadStack& q, std::span<const uint8_t> mips);
    // A context and the dense-grid baseline on `volume`.
    static Expected<std::unique_ptr<HeadlessRenderer>> forDense(const VolumeView& volume);

    // Renders one frame and waits until the GPU has finished it.
    Status renderFrame(const RenderSettings& settings);
    // The last frame.
    Status readback(Image& out);

    // Renderer, GL version and platform, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core
    // Profile) Mesa 22.3.6, egl-surfaceless".
    const std::string& description() const { return mContext->description(); }
    uint64_t deviceBytes() const { return mCaster->deviceBytes(); }

private:
    HeadlessRenderer() = default;
    std::unique_ptr<Context> mContext;
    std::unique_ptr<RayCaster> mCaster;
};

}  // namespace qs::gl
