// QuadStack — heightfield codecs (paper §5.4; format-spec/codec-block.md).
//
// A heightfield is a w × h grid of heights (row-major, x fastest) in [0, 2^32). A codec
// turns it into a HeightfieldRecord (codec id, parameter, base value) plus a payload in
// the heightfield data section. Every codec gives random access to one height in O(1)
// (heightfieldSample), decodes a whole field or a rectangle, and states a worst-case
// payload size.
//
//   constant  every sample equals `base`; no payload
//   raw16     base + u16 per sample
//   raw32     u32 per sample
//   block     blocks of 4×4, 8×8 or 16×16 samples, per block the better of two predictors
//             (block minimum; bilinear from anchors on the block corners), a bit width
//             and the residuals bit-packed in Morton order (qs/detail/block_codec.h)
//   rice      (format 1.1) the blocks, predictors and anchors of `block`, the residuals
//             Rice-coded per block: K low bits at fixed width, quotients in unary, found
//             by popcount (qs/detail/rice_codec.h)
//
// Decoders are safe on untrusted input once validateHeightfield() has accepted the
// payload; the file reader runs it on every heightfield when it loads a file.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "qs/detail/block_codec.h"
#include "qs/detail/rice_codec.h"
#include "qs/layout.h"
#include "qs/status.h"

namespace qs {

enum class CodecChoice : uint8_t {
    kAuto = 0,   // per heightfield, the smallest of raw and block (every block size allowed): format 1.0
    kRaw = 1,    // raw16 where the range fits 16 bits, else raw32
    kBlock = 2,  // the block codec
    kRice = 3,   // the Rice codec (codec 5: the file becomes format 1.1)
    kBest = 4,   // per heightfield, the smallest of raw, block and Rice (format 1.1 where Rice is chosen)
};

struct HfEncodeOptions {
    CodecChoice codec = CodecChoice::kAuto;
    // Block size of the block codec: 4, 8 or 16 samples; 0 lets the encoder pick the one
    // that gives the smallest payload for each heightfield.
    uint32_t blockSize = 0;
    // Quantisation grid of lossy builds: when every height lies on the grid
    // {k · quantStep : k · quantStep < quantTop} ∪ {quantTop}, the block codec stores grid
    // indices instead of heights (log2(quantStep) bits fewer per residual). Heights off
    // the grid are stored exactly. quantStep = 1 disables it.
    uint32_t quantStep = 1;
    uint32_t quantTop = UINT32_MAX;
};

// Appends the payload of `heights` (w * h values) to `out` (padded to a multiple of 4
// bytes) and fills `rec` (codec, param, base; `offset` is set to the payload's offset
// in `out`, `depth` and `flags` are left to the caller). A constant field always uses
// the constant codec. Fails with kInvalidArgument when the sizes do not match or an
// option is out of range, kLimitExceeded when a forced block payload would exceed the
// codec's 2^32-word addressing.
Status encodeHeightfield(std::span<const uint32_t> heights, uint32_t w, uint32_t h,
                         const HfEncodeOptions& options, layout::HeightfieldRecord& rec,
                         std::vector<uint8_t>& out);

// Worst-case payload size in bytes of any codec (any option) for a w × h heightfield.
uint64_t heightfieldEncodeBound(uint32_t w, uint32_t h);

// Checks that `size` payload bytes are a well-formed encoding of a w × h heightfield
// under `rec` (known codec and parameter, exact size, every internal offset, bit width
// and field in range, reserved bits zero). Never reads outside [payload, payload + size).
// After it returns ok, heightfieldSample() on any lx < w, ly < h reads only inside the
// payload.
Status validateHeightfield(const layout::HeightfieldRecord& rec, const uint8_t* payload,
                           uint64_t size, uint32_t w, uint32_t h);

// Decodes the whole heightfield into out (w * h values, row-major). Validates first.
Status decodeHeightfield(const layout::HeightfieldRecord& rec, const uint8_t* payload,
                         uint64_t size, uint32_t w, uint32_t h, std::span<uint32_t> out);

// Decodes the rectangle `r` (local coordinates, inside [0, w) × [0, h)) into out
// (r.w * r.h values, row-major). Validates first.
Status decodeHeightfieldRect(const layout::HeightfieldRecord& rec, const uint8_t* payload,
                             uint64_t size, uint32_t w, uint32_t h, const layout::Rect& r,
                             std::span<uint32_t> out);

// Where the bytes of one payload go (for the size breakdown of `qs info` and the
// benchmarks). Fields that do not apply to a codec are 0.
struct HeightfieldPayloadStats {
    uint64_t samples = 0;
    uint64_t totalBytes = 0;     // the payload
    uint64_t headerBytes = 0;    // block: fixed header + group records (offset + block descriptors)
    uint64_t anchorBytes = 0;    // block: the bilinear anchor grid
    uint64_t residualBytes = 0;  // block: packed residuals incl. per-group padding; raw: samples
    uint64_t guardBytes = 0;     // block: the trailing guard; raw16: padding to 4 bytes
    uint64_t blocks = 0, blocksBilinear = 0, blocksFlat = 0;  // block: counts (flat: width 0)
};

// Statistics of a payload that validateHeightfield() accepts (validates first).
Expected<HeightfieldPayloadStats> analyzeHeightfield(const layout::HeightfieldRecord& rec,
                                                     const uint8_t* payload, uint64_t size,
                                                     uint32_t w, uint32_t h);

// The codecs of this library, one entry per id: everything that dispatches on a codec id
// (validation, decoding, the size breakdown, the statistics of `qs info` / `qs convert`
// and the Python bindings) goes through this table, so that a codec is added in one place
// (plus the inline sampler below and the GLSL one). The rule for an id without an entry
// is the same everywhere: a reader rejects it with kUnknownCodec; counters count it in
// slot 0 (codecSlot()).
struct CodecInfo {
    layout::HfCodec id;
    const char* name;       // as in the spec's codec table (codecName())
    const char* statsName;  // key of its count in the "codecs" objects of the JSON reports and Python
    // Full validation of a payload (validateHeightfield()); fills stats when given.
    Status (*validate)(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                       uint32_t h, HeightfieldPayloadStats* stats);
    // One sample of a validated payload (heightfieldSample() inlines the same).
    uint32_t (*sample)(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t lx,
                       uint32_t ly);
    // The rectangle r (inside the domain) of a validated payload, row-major into out.
    void (*decodeRect)(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t h,
                       const layout::Rect& r, uint32_t* out);
};

// Every codec, in increasing id order.
std::span<const CodecInfo> codecTable();
// The entry of `id`, or nullptr when no codec of this library has that id.
const CodecInfo* findCodec(uint8_t id);
// Counter slot of a codec id: the id itself when known, else 0.
inline uint32_t codecSlot(uint8_t id) { return id > 0 && id < layout::kHfCodecSlots ? id : 0u; }

// Name of a codec id ("constant", "raw16", "raw32", "block", "rice"; "unknown" otherwise).
const char* codecName(uint8_t codec);

// Random access to the height at local column (lx, ly) of a validated heightfield of
// width w. Precondition: lx < w, ly < h. Two to four dependent reads; no allocation.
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
        case layout::HfCodec::kRice: return detail::riceSample(rec, payload, w, lx, ly);
    }
    return 0;
}

}  // namespace qs
