// Baselines "zstd" and "xz": the dense volume compressed as one stream, the archival
// floor of the size table. No random access: a box decode decompresses the stream from
// its start up to the box's last plane (in slabs of planes, so memory stays small).
//
// Payload (after the baseline header, Kind "ZSTD" or "XZ__"): one zstd frame (level 19
// by default, content size recorded) or one .xz stream (liblzma preset 9 by default, the
// same as `xz -9`, with the dictionary capped at the input size, which cannot change
// the output's size), of the w·h·d values laid out as in "dense".
#include <lzma.h>
#include <zstd.h>

#include <algorithm>
#include <functional>

#include "baseline_file.h"
#include "baselines.h"

namespace qs::convert::detail {

namespace {

enum class Codec { kZstd, kXz };

// Called with consecutive planes [zFirst, zFirst + nz) of the decoded volume.
using PlaneSink = std::function<void(const uint8_t* planes, uint32_t zFirst, uint32_t nz)>;

class ArchiveRepresentation final : public PayloadRepresentation {
public:
    ArchiveRepresentation(Codec c, const RepresentationOptions& o)
        : PayloadRepresentation(c == Codec::kZstd ? "zstd" : "xz", c == Codec::kZstd ? kKindZstd : kKindXz, o), mCodec(c) {}

    bool supportsRandomAccess() const override { return false; }

    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override {
        uint32_t v = 0;
        const Box box{x, y, z, x + 1, y + 1, z + 1};
        const size_t a = attrBytes(desc().type);
        uint8_t bytes[4] = {0, 0, 0, 0};
        if (doDecodeBox(box, bytes)) v = loadValue(bytes, 0, a);
        return v;
    }

protected:
    Status doBuild(const VolumeView& v) override {
        return mCodec == Codec::kZstd ? compressZstd(v) : compressXz(v);
    }

    Status adoptPayload(std::span<const uint8_t> payload, const VolumeDesc& desc) override {
        const uint64_t expected = desc.dims.voxels() * attrBytes(desc.type);
        if (mCodec == Codec::kZstd) {
            const unsigned long long size = ZSTD_getFrameContentSize(payload.data(), payload.size());
            if (size == ZSTD_CONTENTSIZE_ERROR)
                return {ErrorCode::kCorrupt, "ZSTD payload: not a zstd frame"};
            if (size != ZSTD_CONTENTSIZE_UNKNOWN && size != expected)
                return {ErrorCode::kCorrupt, "ZSTD payload: frame content size " + std::to_string(size) +
                                                 " is not the volume's " + std::to_string(expected) + " bytes"};
        } else {
            static constexpr uint8_t kXzMagic[6] = {0xFD, '7', 'z', 'X', 'Z', 0x00};
            if (payload.size() < 6 || std::memcmp(payload.data(), kXzMagic, 6) != 0)
                return {ErrorCode::kCorrupt, "XZ__ payload: not an .xz stream"};
        }
        mPayload.assign(payload.begin(), payload.end());
        return Status::ok();
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        const Dims& d = dims();
        const size_t a = attrBytes(desc().type);
        return decodePlanes(box.z1, [&](const uint8_t* planes, uint32_t zFirst, uint32_t nz) {
            const uint32_t zLo = std::max(zFirst, box.z0), zHi = std::min(zFirst + nz, box.z1);
            if (zLo < zHi) copyBoxPlanes(planes, d.w, d.h, zFirst, a, box, zLo, zHi, static_cast<uint8_t*>(out));
        });
    }

private:
    Status compressZstd(const VolumeView& v) {
        ZSTD_CCtx* cctx = ZSTD_createCCtx();
        if (!cctx) return {ErrorCode::kOutOfMemory, "cannot create a zstd context"};
        ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, options().zstdLevel);
        ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 1);
        // Multithreaded compression where libzstd has it (same format, nearly the same size).
        ZSTD_CCtx_setParameter(cctx, ZSTD_c_nbWorkers, int(qs::detail::resolveThreads(options().threads)));
        std::vector<uint8_t> out(ZSTD_compressBound(v.byteSize()));
        const size_t n = ZSTD_compress2(cctx, out.data(), out.size(), v.data(), v.byteSize());
        ZSTD_freeCCtx(cctx);
        if (ZSTD_isError(n)) return {ErrorCode::kIoError, std::string("zstd compression failed: ") + ZSTD_getErrorName(n)};
        out.resize(n);
        out.shrink_to_fit();
        mPayload = std::move(out);
        return Status::ok();
    }

    Status compressXz(const VolumeView& v) {
        lzma_options_lzma lz;
        if (lzma_lzma_preset(&lz, options().xzPreset))
            return {ErrorCode::kInvalidArgument, "invalid xz preset " + std::to_string(options().xzPreset)};
        lz.dict_size = uint32_t(std::clamp<uint64_t>(v.byteSize(), LZMA_DICT_SIZE_MIN, lz.dict_size));
        lzma_filter filters[2] = {{LZMA_FILTER_LZMA2, &lz}, {LZMA_VLI_UNKNOWN, nullptr}};
        std::vector<uint8_t> out(lzma_stream_buffer_bound(v.byteSize()));
        size_t pos = 0;
        const lzma_ret r = lzma_stream_buffer_encode(filters, LZMA_CHECK_CRC64, nullptr, v.data(), v.byteSize(),
                                                     out.data(), &pos, out.size());
        if (r != LZMA_OK) return {ErrorCode::kIoError, "xz compression failed (liblzma error " + std::to_string(int(r)) + ")"};
        out.resize(pos);
        out.shrink_to_fit();
        mPayload = std::move(out);
        return Status::ok();
    }

    // Decompresses planes [0, zEnd) slab by slab into a buffer of at most ~16 MB (at
    // least one plane) and hands every slab to sink.
    Status decodePlanes(uint32_t zEnd, const PlaneSink& sink) const {
        const Dims& d = dims();
        const uint64_t planeBytes = d.columns() * attrBytes(desc().type);
        const uint32_t perSlab = uint32_t(std::clamp<uint64_t>((uint64_t(16) << 20) / planeBytes, 1, zEnd));
        std::vector<uint8_t> slab;
        try {
            slab.resize(size_t(planeBytes * perSlab));
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate a decompression buffer"};
        }
        return mCodec == Codec::kZstd ? decodeZstd(zEnd, perSlab, planeBytes, slab, sink)
                                      : decodeXz(zEnd, perSlab, planeBytes, slab, sink);
    }

    Status truncatedAt(uint64_t done) const {
        return {ErrorCode::kCorrupt, std::string(name()) + " stream ends after " + std::to_string(done) +
                                         " decoded bytes, the volume has " +
                                         std::to_string(dims().voxels() * attrBytes(desc().type))};
    }

    Status decodeZstd(uint32_t zEnd, uint32_t perSlab, uint64_t planeBytes, std::vector<uint8_t>& slab,
                      const PlaneSink& sink) const {
        std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> dctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
        if (!dctx) return {ErrorCode::kOutOfMemory, "cannot create a zstd context"};
        ZSTD_inBuffer in{mPayload.data(), mPayload.size(), 0};
        uint64_t decoded = 0;
        for (uint32_t z = 0; z < zEnd;) {
            const uint32_t nz = std::min(perSlab, zEnd - z);
            ZSTD_outBuffer o{slab.data(), size_t(planeBytes * nz), 0};
            while (o.pos < o.size) {
                const size_t inBefore = in.pos, outBefore = o.pos;
                const size_t r = ZSTD_decompressStream(dctx.get(), &o, &in);
                if (ZSTD_isError(r)) return {ErrorCode::kCorrupt, std::string("zstd stream: ") + ZSTD_getErrorName(r)};
                // r == 0: the frame is complete; no progress: the input is exhausted.
                if (o.pos < o.size && (r == 0 || (in.pos == inBefore && o.pos == outBefore)))
                    return truncatedAt(decoded + o.pos);
            }
            decoded += o.pos;
            sink(slab.data(), z, nz);
            z += nz;
        }
        return Status::ok();
    }

    Status decodeXz(uint32_t zEnd, uint32_t perSlab, uint64_t planeBytes, std::vector<uint8_t>& slab,
                    const PlaneSink& sink) const {
        lzma_stream strm = LZMA_STREAM_INIT;
        if (lzma_stream_decoder(&strm, UINT64_MAX, 0) != LZMA_OK)
            return {ErrorCode::kOutOfMemory, "cannot create an xz decoder"};
        std::unique_ptr<lzma_stream, void (*)(lzma_stream*)> guard(&strm, lzma_end);
        strm.next_in = mPayload.data();
        strm.avail_in = mPayload.size();
        uint64_t decoded = 0;
        for (uint32_t z = 0; z < zEnd;) {
            const uint32_t nz = std::min(perSlab, zEnd - z);
            strm.next_out = slab.data();
            strm.avail_out = size_t(planeBytes * nz);
            while (strm.avail_out > 0) {
                const lzma_ret r = lzma_code(&strm, strm.avail_in ? LZMA_RUN : LZMA_FINISH);
                if (r == LZMA_STREAM_END && strm.avail_out > 0)
                    return truncatedAt(decoded + planeBytes * nz - strm.avail_out);
                if (r != LZMA_OK && r != LZMA_STREAM_END)
                    return {ErrorCode::kCorrupt, "xz stream: liblzma error " + std::to_string(int(r))};
            }
            decoded += planeBytes * nz;
            sink(slab.data(), z, nz);
            z += nz;
        }
        return Status::ok();
    }

    Codec mCodec;
};

}  // namespace

std::unique_ptr<Representation> makeZstdRepresentation(const RepresentationOptions& options) {
    return std::make_unique<ArchiveRepresentation>(Codec::kZstd, options);
}
std::unique_ptr<Representation> makeXzRepresentation(const RepresentationOptions& options) {
    return std::make_unique<ArchiveRepresentation>(Codec::kXz, options);
}

}  // namespace qs::convert::detail
