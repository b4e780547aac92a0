// QuadStack — heightfield codecs (paper §5.4).
//
// A heightfield is a w × h grid of heights (row-major, x fastest) in [0, 2^32). A codec
// turns it into a HeightfieldRecord (codec id, parameter, base value) plus a payload in
// the heightfield data section. Every codec gives random access to one height in O(1)
// (heightfieldSample), decodes a whole field, and states a worst-case payload size.
//
// Decoders are safe on untrusted input once validateHeightfield() has accepted the
// payload; the file reader runs it on every heightfield when it loads a file.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "qs/layout.h"
#include "qs/status.h"

namespace qs {

enum class CodecChoice : uint8_t {
    kAuto = 0,   // per heightfield, the smallest of the lossless codecs
    kRaw = 1,    // raw16 where the range fits 16 bits, else raw32
    kBlock = 2,  // the block codec
};

struct HfEncodeOptions {
    CodecChoice codec = CodecChoice::kAuto;
    uint32_t blockSize = 8;  // block codec: 4, 8 or 16
};

// Appends the payload of `heights` (w * h values) to `out` (padded to a multiple of 4
// bytes) and fills `rec` (codec, param, base; `offset` is set to the payload's offset
// in `out`, `depth` and `flags` are left to the caller).
Status encodeHeightfield(std::span<const uint32_t> heights, uint32_t w, uint32_t h,
                         const HfEncodeOptions& options, layout::HeightfieldRecord& rec,
                         std::vector<uint8_t>& out);

// Worst-case payload size in bytes of any codec for a w × h heightfield.
uint64_t heightfieldEncodeBound(uint32_t w, uint32_t h);

// Checks that `size` payload bytes are a well-formed encoding of a w × h heightfield
// under `rec` (known codec, exact size, internal offsets in range). Never reads outside
// [payload, payload + size).
Status validateHeightfield(const layout::HeightfieldRecord& rec, const uint8_t* payload,
                           uint64_t size, uint32_t w, uint32_t h);

// Decodes the whole heightfield into out (w * h values). Validates first.
Status decodeHeightfield(const layout::HeightfieldRecord& rec, const uint8_t* payload,
                         uint64_t size, uint32_t w, uint32_t h, std::span<uint32_t> out);

namespace detail {
uint32_t blockSample(const layout::HeightfieldRecord& rec, const uint8_t* payload,
                     uint32_t w, uint32_t lx, uint32_t ly);
}  // namespace detail

// Random access to the height at local column (lx, ly) of a validated heightfield of
// width w. Precondition: lx < w, ly < h.
inline uint32_t heightfieldSample(const layout::HeightfieldRecord& rec, const uint8_t* payload,
                                  uint32_t w, uint32_t lx, uint32_t ly) {
    const uint64_t i = uint64_t(ly) * w + lx;
    switch (static_cast<layout::HfCodec>(rec.codec)) {
        case layout::HfCodec::kConstant: return rec.base;
        case layout::HfCodec::kRaw16: {
            uint16_t v;
            std::memcpy(&v, payload + 2 * i, 2);
            return rec.base + v;
        }
        case layout::HfCodec::kRaw32: {
            uint32_t v;
            std::memcpy(&v, payload + 4 * i, 4);
            return v;
        }
        case layout::HfCodec::kBlock: return detail::blockSample(rec, payload, w, lx, ly);
    }
    return 0;
}

}  // namespace qs
