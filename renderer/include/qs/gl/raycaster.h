// QuadStack GL — GPU ray casters that compute the image of qs/render.h: the QuadStack ray
// caster on the file's sections (tree, gstack table, heightfield directory and data,
// MIPS) uploaded unchanged as shader storage buffers, its bricks decoded into a pool of
// palette indices, and the dense-grid baseline (a 3D texture walked by a voxel DDA).
// Both read the transfer function as a buffer of
// {r, g, b, k} texels built with the CPU's detail::render::makeTexel, and write an RGBA32F
// colour and an R32F depth texture that readback() turns into a qs::Image.
//
// Every call needs the GL 4.5 context current on which the caster was created.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "qs/quadstack.h"
#include "qs/render.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs::gl {

class RayCaster {
public:
    virtual ~RayCaster();
    RayCaster(const RayCaster&) = delete;
    RayCaster& operator=(const RayCaster&) = delete;

    // Checks the settings (checkRenderSettings and the GL image size limit) and issues the
    // frame: the compute dispatches into the caster's textures, resized to the settings'
    // size. Returns without waiting for the last dispatch (QuadStackGl waits for each of
    // the others to learn how many rays are left).
    Status dispatch(const RenderSettings& settings);
    // Waits for the last dispatched frame and copies it into `out` (resized).
    Status readback(Image& out);
    // dispatch() then readback().
    Expected<Image> render(const RenderSettings& settings);
    // Blocks until the GPU has finished every command issued (for timing).
    void finish() const;

    // GL names of the RGBA32F colour and R32F depth textures of the last frame (row 0 of
    // the texture is the image's top row); 0 before the first dispatch.
    uint32_t colourTexture() const { return mColour; }
    uint32_t depthTexture() const { return mDepth; }
    uint32_t width() const { return mWidth; }
    uint32_t height() const { return mHeight; }
    // Bytes of GPU buffers and textures this caster uploaded (the data it renders from).
    uint64_t deviceBytes() const { return mDeviceBytes; }
    const Dims& dims() const { return mDims; }

protected:
    RayCaster() = default;
    // Per frame: the transfer function texels, in the table order the shader indexes.
    virtual std::vector<float> texels(const TransferFunction& tf) const = 0;
    // Per frame: binds the caster's data and sets its own uniforms.
    virtual void bindData() const = 0;
    // Per frame, with the program in use and the frame's bindings made: casts every pixel
    // of the width × height frame. One dispatch of 8 × 8 groups by default.
    virtual Status launch(uint32_t width, uint32_t height);

    Dims mDims;
    uint32_t mProgram = 0;  // owned by the subclass's Program
    uint64_t mDeviceBytes = 0;

private:
    Status ensureTargets(uint32_t width, uint32_t height);
    uint32_t mColour = 0, mDepth = 0, mTexels = 0;
    uint64_t mTexelBytes = 0;
    uint32_t mWidth = 0, mHeight = 0;
};

// The QuadStack ray caster (qs/render.h "The QuadStack traversal", the GLSL port of
// libqs/src/render_quadstack.cpp). Resumable: a frame is cast in bands of at most
// kBandPixels pixels, each by dispatches in which a ray takes at most kStepsPerDispatch
// steps of the traversal; the rays left unfinished keep their state in a buffer and are
// dispatched again until none is left. No invocation runs long enough to meet a loop
// limit (Mesa llvmpipe ends every loop of an invocation after 65535 iterations in all)
// or a GPU watchdog, whatever the length of its ray. dispatch() therefore waits for each
// band's dispatches to learn how many rays are left (one 4-byte readback per dispatch).
class QuadStackGl final : public RayCaster {
public:
    // Traversal steps (loop iterations weighted by the loops they run) per ray and
    // dispatch; far below llvmpipe's limit even where the 8 rays it runs in lockstep
    // diverge.
    static constexpr uint32_t kStepsPerDispatch = 2048;
    // Pixels per band: bounds the ray state buffer (48 bytes a pixel).
    static constexpr uint32_t kBandPixels = 1u << 20;

    // Uploads q's sections and `mips` (q's MIPS section or one built for it, e.g.
    // QuadStackRenderer::mipmaps()), and the brick pool: the voxels of q's brick
    // intervals (format 1.1, Brick_Intervals) decoded into palette indices. q must have
    // passed validateStructure (as every QuadStack read or built has). kLimitExceeded when
    // a section or the brick pool exceeds GL_MAX_SHADER_STORAGE_BLOCK_SIZE (the message
    // names it, its size and the limit), the pool holds 2^32 voxels or more, or the
    // volume's dimensions exceed 2^31 - 1; kUnsupported without a GL 4.5 context. q must
    // outlive the caster only during create (the sections are copied).
    //
    // Heightfields of the block and Rice codecs are decoded at upload into raw16 (raw32
    // where the depth is 2^16 or more) fields, which the shader reads with one load, when
    // the decoded heightfield data fits kDecodedHeightfieldBytes and the storage block
    // limit; otherwise the block fields go up as stored and Rice fields transcoded to the
    // block codec. The heights, and so the image, are the same either way.
    static Expected<std::unique_ptr<QuadStackGl>> create(const QuadStack& q, std::span<const uint8_t> mips);
    static constexpr uint64_t kDecodedHeightfieldBytes = uint64_t(1) << 30;
    ~QuadStackGl() override;

    // Bytes of the brick pool: the voxels of every brick interval, decoded at upload into
    // palette indices of 1, 2 or 4 bytes (brick voxels × index bytes, rounded up to 4);
    // 0 without bricks. Part of deviceBytes().
    uint64_t brickPoolBytes() const { return mBrickPoolBytes; }
    // Dispatches the last frame took (one per band at least).
    uint32_t lastDispatches() const { return mDispatches; }
    // Sets the steps a ray takes per dispatch (at least 1; kStepsPerDispatch by default).
    // Any budget gives the same image; a smaller one only takes more dispatches.
    void setStepsPerDispatch(uint32_t steps) { mSteps = std::max<uint32_t>(steps, 1); }

private:
    QuadStackGl() = default;
    std::vector<float> texels(const TransferFunction& tf) const override;
    void bindData() const override;
    Status launch(uint32_t width, uint32_t height) override;
    uint32_t mDispatches = 0;
    uint64_t mBrickPoolBytes = 0;
    uint32_t mSteps = kStepsPerDispatch;
    struct State;
    std::unique_ptr<State> mState;
};

// The dense-grid baseline: a 3D texture of value indices (R8UI / R16UI / R32UI by the
// number of distinct values) walked by the voxel DDA.
class DenseGl final : public RayCaster {
public:
    // Uploads the volume. kLimitExceeded when a side exceeds GL_MAX_3D_TEXTURE_SIZE
    // (named with both numbers).
    static Expected<std::unique_ptr<DenseGl>> create(const VolumeView& volume);
    ~DenseGl() override;

private:
    DenseGl() = default;
    std::vector<float> texels(const TransferFunction& tf) const override;
    void bindData() const override;
    struct State;
    std::unique_ptr<State> mState;
};

}  // namespace qs::gl
