// QuadStack — the Rice heightfield codec (codec id 5, format 1.1 feature Codec_5):
// layout constants and the inline random-access sampler. Normative description:
// format-spec/codec-rice.md.
//
// The grid, the codes, the blocks, the anchors and the Morton order of the cells are
// those of the block codec (codec 4, qs/detail/block_codec.h). What differs is how a
// block's residuals are stored: per block a predictor (minimum or bilinear), a Rice
// parameter K and the residuals (zigzag-mapped for bilinear blocks) split into their K
// low bits, packed at fixed width, and their quotients, coded in unary (q zero bits
// then a one). The low bits of a cell are at a fixed offset; its quotient is found by
// counting ones (popcount) up to the cell's rank and zeros after it. A block whose
// residuals are all zero stores no residual bits (K = Zero_Block).
//
//   payload (4-byte words, fields LSB first)
//   +--------+-------------------------------------+---------+--------------------+-------+
//   | header | group records: per row of blocks,    | anchors | block data, per    | guard |
//   | 5 or 7 | ceil(blocks/G) × [u32 data offset   | bit     | group, bit-packed, | 8 B   |
//   | words  |  + G block prefixes of Prefix_Bits]  | array   | word-padded        | zero  |
//   +--------+-------------------------------------+---------+--------------------+-------+
//
//   block data: [Mode: Has_Anchors bits][K: 6 bits][Base: Base_Bits, Mode 0 only]
//               [low bits: n × K][unary quotients: n ones, sum(q) zeros]   (K <= 32)
#pragma once

#include <bit>
#include <cstdint>

#include "qs/detail/block_codec.h"

namespace qs::detail {

// The header words 0 to 3, 5 and 6 and the Height, group and anchor arithmetic are those of
// codec 4 (groupRecordWord, cellRank, anchorPrediction, codeHeight in block_codec.h).
inline constexpr uint32_t kRiceHeaderWords = 5;
inline constexpr uint32_t kRiceQuantWords = 2;
inline constexpr uint32_t kRiceGuardBytes = 8;
inline constexpr uint32_t kRiceKBits = 6;
inline constexpr uint32_t kRiceMaxK = 32;        // K in 0..32: Rice parameter
inline constexpr uint32_t kRiceZeroBlock = 33;   // K = 33: every residual of the block is 0
inline constexpr uint32_t kRiceMaxPrefixBits = 24;
inline constexpr uint32_t kRiceMaxGroupLog2 = 4;

// Word indices of the header fields, named as in codec-rice.md "Header".
namespace rice_header {
inline constexpr uint32_t Layout_Info = 0;
inline constexpr uint32_t Height = 1;
inline constexpr uint32_t Anchor_Offset = 2;
inline constexpr uint32_t Row_Stride = 3;
inline constexpr uint32_t Group_Stride = 4;
inline constexpr uint32_t Step = 5;  // only when Quantized
inline constexpr uint32_t Top = 6;   // only when Quantized
}  // namespace rice_header
static_assert(kRiceHeaderWords == kBlockHeaderWords && kRiceQuantWords == kBlockQuantWords &&
              kRiceGuardBytes == kBlockGuardBytes && rice_header::Height == block_header::Height &&
              rice_header::Anchor_Offset == block_header::Anchor_Offset &&
              rice_header::Row_Stride == block_header::Row_Stride && rice_header::Step == block_header::Step &&
              rice_header::Top == block_header::Top);

// Layout_Info (header word 0) bit fields.
struct RiceInfo {
    uint32_t baseBits = 0;    // bits 0..5: width of a block's Base and of an anchor (0..32)
    uint32_t prefixBits = 0;  // bits 6..10: width of a group record's block prefixes (0..24)
    uint32_t groupLog2 = 0;   // bits 11..13: log2 of blocks per group (0..4)
    uint32_t hasAnchors = 0;  // bit 14: anchors present, blocks carry a Mode bit
    uint32_t quantized = 0;   // bit 15: Step and Top words follow the header
    static constexpr uint32_t kReservedMask = 0xFFFF0000u;

    static RiceInfo unpack(uint32_t w) {
        RiceInfo i;
        i.baseBits = w & 63u;
        i.prefixBits = (w >> 6) & 31u;
        i.groupLog2 = (w >> 11) & 7u;
        i.hasAnchors = (w >> 14) & 1u;
        i.quantized = (w >> 15) & 1u;
        return i;
    }
    uint32_t pack() const { return baseBits | prefixBits << 6 | groupLog2 << 11 | hasAnchors << 14 | quantized << 15; }
    uint32_t headerWords() const { return kRiceHeaderWords + (quantized ? kRiceQuantWords : 0); }
    // 1 data-offset word + G prefixes rounded up to whole words.
    uint32_t groupWords() const { return 1u + (((prefixBits << groupLog2) + 31u) >> 5); }
};

// The fields at the start of a block's data.
struct RiceBlockHead {
    uint32_t mode, k, base;
    uint32_t bits;  // length of these fields
};
inline RiceBlockHead riceBlockHead(const uint8_t* payload, uint64_t bit, const RiceInfo& info) {
    const uint64_t v = readBits(payload, bit, info.hasAnchors + kRiceKBits + info.baseBits);
    RiceBlockHead h;
    h.mode = uint32_t(v) & info.hasAnchors;
    h.k = uint32_t(v >> info.hasAnchors) & ((1u << kRiceKBits) - 1);
    const uint32_t baseBits = h.mode ? 0u : info.baseBits;
    h.base = uint32_t((v >> (info.hasAnchors + kRiceKBits)) & lowMask(baseBits));
    h.bits = info.hasAnchors + kRiceKBits + baseBits;
    return h;
}

// Position (0..63) of the r-th set bit (r from 0) of v, which has more than r set bits.
inline uint32_t selectBit(uint64_t v, uint32_t r) {
    uint32_t at = 0;
    for (;;) {
        const uint32_t c = uint32_t(std::popcount(v & 0xFFu));
        if (r < c) break;
        r -= c;
        v >>= 8;
        at += 8;
    }
    uint32_t b = uint32_t(v & 0xFFu);
    for (; r; --r) b &= b - 1;
    return at + uint32_t(std::countr_zero(b));
}

// The quotient of the residual of rank idx in the unary stream at bit `start`: the number
// of zeros after the idx-th one (from 1; from `start` when idx = 0). Reads in 56-bit
// steps; a validated payload holds every one it looks for.
inline uint32_t riceQuotient(const uint8_t* payload, uint64_t start, uint32_t idx) {
    uint64_t bit = start;
    while (idx) {
        const uint64_t v = readBits(payload, bit, 56);
        const uint32_t c = uint32_t(std::popcount(v));
        if (c >= idx) {
            bit += selectBit(v, idx - 1) + 1;
            break;
        }
        idx -= c;
        bit += 56;
    }
    uint32_t q = 0;
    for (;;) {
        const uint64_t v = readBits(payload, bit, 56);
        if (v) return q + uint32_t(std::countr_zero(v));
        q += 56;
        bit += 56;
    }
}

inline uint32_t unzigzag(uint32_t z) { return (z >> 1) ^ (0u - (z & 1u)); }
inline uint32_t zigzag(uint32_t r) { return (r << 1) ^ (0u - (r >> 31)); }  // r as int32, mod 2^32

// The hot path of heightfieldSample for codec 5 on a validated payload.
inline uint32_t riceSample(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t lx,
                           uint32_t ly) {
    const RiceInfo info = RiceInfo::unpack(loadLe32(payload + 4 * rice_header::Layout_Info));
    const uint32_t p = rec.param, B = 1u << p;
    const uint32_t bx = lx >> p, by = ly >> p, u = lx & (B - 1), v = ly & (B - 1);
    const uint64_t recWord = groupRecordWord(payload, info.quantized, info.groupLog2,
                                             loadLe32(payload + 4 * rice_header::Group_Stride), bx, by);
    const uint32_t slot = bx & ((1u << info.groupLog2) - 1);
    const uint64_t prefix = readBits(payload, (recWord + 1) * 32 + uint64_t(slot) * info.prefixBits, info.prefixBits);
    const uint64_t start = uint64_t(loadLe32(payload + 4 * recWord)) * 32 + prefix;
    const RiceBlockHead head = riceBlockHead(payload, start, info);
    uint32_t r = 0;
    if (head.k != kRiceZeroBlock) {
        uint32_t pw, ph;
        const uint32_t idx = cellRank(payload, w, p, bx, by, u, v, pw, ph);
        const uint64_t lowAt = start + head.bits;
        const uint32_t low = uint32_t(readBits(payload, lowAt + uint64_t(idx) * head.k, head.k));
        const uint32_t q = riceQuotient(payload, lowAt + uint64_t(pw * ph) * head.k, idx);
        const uint32_t z = uint32_t((uint64_t(q) << head.k) | low);
        r = head.mode ? unzigzag(z) : z;
    }
    const uint32_t code =
        rec.base + r + (head.mode ? anchorPrediction(payload, info.baseBits, w, p, bx, by, u, v) : head.base);
    return codeHeight(payload, info.quantized, code);
}

// Out-of-line parts (rice_codec.cpp), as for the block codec.
Status riceEncode(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t log2Block, uint32_t codeBase,
                  uint32_t step, uint32_t top, std::vector<uint8_t>& out);
Status riceValidate(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                    uint32_t h, HeightfieldPayloadStats* stats);
void riceDecodeRect(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t h,
                    const layout::Rect& r, uint32_t* out);
uint64_t riceEncodeBound(uint32_t w, uint32_t h, uint32_t log2Block);

}  // namespace qs::detail
