// Heightfield codecs: constant, raw16 (offset from a base), raw32; dispatch for block.
#include "qs/codec.h"

#include <algorithm>
#include <string>

namespace qs {

namespace {

void appendLe16(std::vector<uint8_t>& out, uint16_t v) {
    out.push_back(uint8_t(v));
    out.push_back(uint8_t(v >> 8));
}
void appendLe32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
void padTo4(std::vector<uint8_t>& out) {
    while (out.size() % 4) out.push_back(0);
}

uint64_t rawPayloadSize(layout::HfCodec codec, uint64_t samples) {
    switch (codec) {
        case layout::HfCodec::kConstant: return 0;
        case layout::HfCodec::kRaw16: return (samples * 2 + 3) / 4 * 4;
        case layout::HfCodec::kRaw32: return samples * 4;
        default: return 0;
    }
}

}  // namespace

uint64_t heightfieldEncodeBound(uint32_t w, uint32_t h) {
    return uint64_t(w) * h * 4 + 64;
}

Status encodeHeightfield(std::span<const uint32_t> heights, uint32_t w, uint32_t h,
                         const HfEncodeOptions& options, layout::HeightfieldRecord& rec,
                         std::vector<uint8_t>& out) {
    const uint64_t n = uint64_t(w) * h;
    if (heights.size() != n || n == 0)
        return {ErrorCode::kInvalidArgument, "heightfield of " + std::to_string(heights.size()) +
                                                 " samples does not match " + std::to_string(w) + "x" +
                                                 std::to_string(h)};
    const auto [mn, mx] = std::minmax_element(heights.begin(), heights.end());
    rec = {};
    rec.offset = out.size();
    if (*mn == *mx) {
        rec.codec = uint8_t(layout::HfCodec::kConstant);
        rec.base = *mn;
        return Status::ok();
    }
    if (options.codec == CodecChoice::kBlock)
        return {ErrorCode::kUnsupported, "the block heightfield codec is not available in this build"};
    if (uint64_t(*mx) - *mn <= 0xFFFF) {
        rec.codec = uint8_t(layout::HfCodec::kRaw16);
        rec.base = *mn;
        out.reserve(out.size() + n * 2 + 4);
        for (uint32_t v : heights) appendLe16(out, uint16_t(v - *mn));
    } else {
        rec.codec = uint8_t(layout::HfCodec::kRaw32);
        out.reserve(out.size() + n * 4);
        for (uint32_t v : heights) appendLe32(out, v);
    }
    padTo4(out);
    return Status::ok();
}

Status validateHeightfield(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size,
                           uint32_t w, uint32_t h) {
    (void)payload;
    const uint64_t n = uint64_t(w) * h;
    const auto codec = static_cast<layout::HfCodec>(rec.codec);
    switch (codec) {
        case layout::HfCodec::kConstant:
        case layout::HfCodec::kRaw16:
        case layout::HfCodec::kRaw32: {
            if (codec == layout::HfCodec::kRaw32 && rec.base != 0)
                return {ErrorCode::kCorrupt, "raw32 heightfield has a non-zero base"};
            const uint64_t want = rawPayloadSize(codec, n);
            if (size != want)
                return {ErrorCode::kCorrupt, "heightfield payload is " + std::to_string(size) + " bytes, codec " +
                                                 std::to_string(rec.codec) + " over " + std::to_string(w) + "x" +
                                                 std::to_string(h) + " needs " + std::to_string(want)};
            if (codec == layout::HfCodec::kRaw16 && rec.base > 0xFFFFFFFFu - 0xFFFFu) {
                // base + u16 must not wrap: check the actual samples.
                for (uint64_t i = 0; i < n; ++i) {
                    const uint32_t v = uint32_t(payload[2 * i]) | uint32_t(payload[2 * i + 1]) << 8;
                    if (uint64_t(rec.base) + v > 0xFFFFFFFFu)
                        return {ErrorCode::kCorrupt, "raw16 heightfield sample overflows 32 bits"};
                }
            }
            return Status::ok();
        }
        default: break;
    }
    return {ErrorCode::kUnknownCodec, "unknown heightfield codec id " + std::to_string(rec.codec)};
}

Status decodeHeightfield(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                         uint32_t h, std::span<uint32_t> out) {
    QS_RETURN_IF_ERROR(validateHeightfield(rec, payload, size, w, h));
    if (out.size() != uint64_t(w) * h)
        return {ErrorCode::kInvalidArgument, "output span does not match the heightfield size"};
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) out[size_t(y) * w + x] = heightfieldSample(rec, payload, w, x, y);
    return Status::ok();
}

namespace detail {
uint32_t blockSample(const layout::HeightfieldRecord&, const uint8_t*, uint32_t, uint32_t, uint32_t) {
    return 0;  // unreachable: validateHeightfield rejects the block codec in this build
}
}  // namespace detail

}  // namespace qs
