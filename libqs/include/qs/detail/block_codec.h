// QuadStack — the block heightfield codec (codec id 4): layout constants and the
// inline random-access sampler. Normative description: format-spec/codec-block.md.
//
// A heightfield of w × h samples is cut into blocks of B × B samples (B = 2^param,
// param in 2..4; edge blocks are partial). Heights are first mapped to codes (the
// height itself, or its index on a lossy build's quantisation grid); per block the
// codes are predicted by the block minimum or by bilinear interpolation between four
// anchors (the codes at the block corners, shared with the neighbouring blocks), and
// the residuals are bit-packed, all with the block's bit width, in Morton order of
// their in-block coordinates (cells outside the heightfield skipped).
//
//   payload (4-byte words, fields LSB first)
//   +--------+--------------------------------------+---------+-------------+-------+
//   | header | group records: per row of blocks,     | anchors | residuals,  | guard |
//   | 5 or 7 | ceil(blocks/G) × [u32 residual offset | bit     | per group,  | 8 B   |
//   | words  |  + G block descriptors, bit-packed]   | array   | word-padded | zero  |
//   +--------+--------------------------------------+---------+-------------+-------+
//
// A block descriptor is [width | mode | base | prefix] with per-heightfield field
// widths; `prefix` is the sum of the widths of the blocks before it in its group, so the
// block's residuals start at group offset + prefix × (samples per full block of the row):
// one sample costs the header, one group record read and one packed read (plus two
// anchor reads for bilinear blocks), with 32-bit arithmetic throughout except for the
// bit offsets, so that the GLSL port needs no 64-bit integers. The header repeats the
// strides derived from its field widths (validated to match) to keep them off the
// dependent chain of a random access.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "qs/layout.h"
#include "qs/status.h"

namespace qs {

struct HeightfieldPayloadStats;

namespace detail {

inline constexpr uint32_t kBlockMinLog2 = 2;       // 4 × 4
inline constexpr uint32_t kBlockMaxLog2 = 4;       // 16 × 16
inline constexpr uint32_t kBlockMaxGroupLog2 = 4;  // at most 16 blocks per group
inline constexpr uint32_t kBlockHeaderWords = 5;
inline constexpr uint32_t kBlockQuantWords = 2;    // Step, Top (when Quantized)
inline constexpr uint32_t kBlockGuardBytes = 8;
inline constexpr uint32_t kBlockMaxPrefixBits = 9;  // prefix <= 15 × 32

// Word indices of the header fields, named as in codec-block.md "Header".
namespace block_header {
inline constexpr uint32_t Layout_Info = 0;
inline constexpr uint32_t Height = 1;
inline constexpr uint32_t Anchor_Offset = 2;
inline constexpr uint32_t Row_Stride = 3;
inline constexpr uint32_t Strides = 4;  // Group_Stride | Descriptor_Bits << 16
inline constexpr uint32_t Step = 5;     // only when Quantized
inline constexpr uint32_t Top = 6;      // only when Quantized
}  // namespace block_header

// Layout_Info (header word 0) bit fields.
struct BlockInfo {
    uint32_t baseBits = 0;    // bits 0..5: width of descriptor `base` and of anchors (0..32)
    uint32_t widthBits = 0;   // bits 6..8: width of descriptor `width` (0..6)
    uint32_t prefixBits = 0;  // bits 9..12: width of descriptor `prefix` (0..9)
    uint32_t groupLog2 = 0;   // bits 13..15: log2 of blocks per group (0..4)
    uint32_t hasAnchors = 0;  // bit 16: anchors present, descriptors carry a mode bit
    uint32_t quantized = 0;   // bit 17: Step and Top words follow the header
    static constexpr uint32_t kReservedMask = 0xFFFC0000u;

    static BlockInfo unpack(uint32_t w) {
        BlockInfo i;
        i.baseBits = w & 63u;
        i.widthBits = (w >> 6) & 7u;
        i.prefixBits = (w >> 9) & 15u;
        i.groupLog2 = (w >> 13) & 7u;
        i.hasAnchors = (w >> 16) & 1u;
        i.quantized = (w >> 17) & 1u;
        return i;
    }
    uint32_t pack() const {
        return baseBits | widthBits << 6 | prefixBits << 9 | groupLog2 << 13 | hasAnchors << 16 | quantized << 17;
    }
    uint32_t descriptorBits() const { return widthBits + hasAnchors + baseBits + prefixBits; }
    uint32_t headerWords() const { return kBlockHeaderWords + (quantized ? kBlockQuantWords : 0); }
    // 1 offset word + G descriptors rounded up to whole words.
    uint32_t groupWords() const { return 1u + (((descriptorBits() << groupLog2) + 31u) >> 5); }
};

inline uint32_t loadLe32(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

// Header word `field` (a block_header:: index) of a payload.
inline uint32_t headerWord(const uint8_t* payload, uint32_t field) { return loadLe32(payload + 4 * field); }

// Bits [bit, bit + n) of an LSB-first bit stream, n <= 57. Reads the 8 bytes from byte
// bit / 8: validated payloads end with a guard so that this stays inside them.
inline uint64_t readBits(const uint8_t* p, uint64_t bit, uint32_t n) {
    uint64_t v;
    std::memcpy(&v, p + (bit >> 3), 8);
    return (v >> (bit & 7)) & ((uint64_t(1) << n) - 1);
}

inline uint64_t lowMask(uint32_t n) { return (uint64_t(1) << n) - 1; }

// The fields of a block descriptor (codec-block.md "Block descriptor"), LSB first:
// Width, Mode (only with anchors), Base, Prefix.
struct BlockDescriptor {
    uint32_t width, mode, base, prefix;
};
inline BlockDescriptor unpackDescriptor(uint64_t d, const BlockInfo& info) {
    const uint32_t modeAt = info.widthBits, baseAt = modeAt + info.hasAnchors, prefixAt = baseAt + info.baseBits;
    return {uint32_t(d & lowMask(info.widthBits)), uint32_t(d >> modeAt) & info.hasAnchors,
            uint32_t((d >> baseAt) & lowMask(info.baseBits)), uint32_t(d >> prefixAt)};
}

// Morton index of (u, v) in a 16 × 16 square: u in the even bits (x fastest).
inline uint32_t morton(uint32_t u, uint32_t v) {
    auto spread = [](uint32_t x) {
        x = (x | (x << 2)) & 0x33u;
        return (x | (x << 1)) & 0x55u;
    };
    return spread(u) | spread(v) << 1;
}

inline void demorton(uint32_t m, uint32_t& u, uint32_t& v) {
    auto compact = [](uint32_t x) {
        x &= 0x55u;
        x = (x | (x >> 1)) & 0x33u;
        return (x | (x >> 2)) & 0x0Fu;
    };
    u = compact(m);
    v = compact(m >> 1);
}

// Rank of cell (u, v) in the Morton order of the cells of [0, pw) × [0, ph) inside a
// 2^p square: the number of those cells that come before it. Equals morton(u, v) for a
// full block. Per level, the quadrants before the cell's one are counted by their
// intersection with the rectangle.
inline uint32_t blockRank(uint32_t u, uint32_t v, uint32_t pw, uint32_t ph, uint32_t p) {
    const auto clampTo = [](int32_t x, int32_t hi) { return x < 0 ? 0 : x > hi ? hi : x; };
    int32_t rank = 0, ox = 0, oy = 0;
    for (int32_t l = int32_t(p) - 1; l >= 0; --l) {
        const int32_t s = 1 << l;
        const int32_t a = int32_t(u >> l) & 1, b = int32_t(v >> l) & 1;
        if (b) rank += clampTo(int32_t(ph) - oy, s) * clampTo(int32_t(pw) - ox, 2 * s);
        if (a) rank += clampTo(int32_t(pw) - ox, s) * clampTo(int32_t(ph) - oy - b * s, s);
        ox += a * s;
        oy += b * s;
    }
    return uint32_t(rank);
}

// Bilinear prediction at (u, v) of a 2^p block from its four anchors (relative codes).
// The weights sum to 2^(2p); baseBits + 2p <= 31 keeps every term in 32 bits.
inline uint32_t bilinear(uint32_t a00, uint32_t a10, uint32_t a01, uint32_t a11, uint32_t u, uint32_t v,
                         uint32_t p) {
    const uint32_t B = 1u << p;
    const uint32_t sum = a00 * (B - u) * (B - v) + a10 * u * (B - v) + a01 * (B - u) * v + a11 * u * v;
    return (sum + (1u << (2 * p - 1))) >> (2 * p);
}

// Number of blocks along an axis of n samples (no overflow for n near 2^32).
inline uint32_t blockCount(uint32_t n, uint32_t p) { return (n >> p) + ((n & ((1u << p) - 1)) != 0); }

// The parts of a random access that codec 5 (qs/detail/rice_codec.h) shares: its header
// words 0 to 3, 5 and 6 are those of block_header, and so are its groups and anchors.

// Word index of the group record of block (bx, by): the header, then Row_Stride words per
// row of blocks and groupStride words per group of 2^groupLog2 blocks.
inline uint64_t groupRecordWord(const uint8_t* payload, uint32_t quantized, uint32_t groupLog2, uint32_t groupStride,
                                uint32_t bx, uint32_t by) {
    return kBlockHeaderWords + kBlockQuantWords * quantized +
           uint64_t(by) * headerWord(payload, block_header::Row_Stride) + uint64_t(bx >> groupLog2) * groupStride;
}

// Rank of cell (u, v) in the Morton order of the cells of block (bx, by) (blocks of 2^p in
// a w-wide heightfield of Height rows); pw, ph: the block's size.
inline uint32_t cellRank(const uint8_t* payload, uint32_t w, uint32_t p, uint32_t bx, uint32_t by, uint32_t u,
                         uint32_t v, uint32_t& pw, uint32_t& ph) {
    const uint32_t B = 1u << p;
    pw = std::min(B, w - bx * B);
    ph = std::min(B, headerWord(payload, block_header::Height) - by * B);
    return (pw == B && ph == B) ? morton(u, v) : blockRank(u, v, pw, ph, p);
}

// Bilinear prediction at (u, v) of block (bx, by) from the anchor grid of a validated
// payload (Base_Bits `bb` per anchor, blockCount(w, p) + 1 anchors a row): two reads of
// two neighbouring anchors each.
inline uint32_t anchorPrediction(const uint8_t* payload, uint32_t bb, uint32_t w, uint32_t p, uint32_t bx, uint32_t by,
                                 uint32_t u, uint32_t v) {
    const uint32_t bw = blockCount(w, p);
    const uint64_t abit =
        uint64_t(headerWord(payload, block_header::Anchor_Offset)) * 32 + (uint64_t(by) * (bw + 1) + bx) * bb;
    const uint64_t lo = readBits(payload, abit, 2 * bb);
    const uint64_t hi = readBits(payload, abit + uint64_t(bw + 1) * bb, 2 * bb);
    const uint32_t m = uint32_t(lowMask(bb));
    return bilinear(uint32_t(lo) & m, uint32_t(lo >> bb), uint32_t(hi) & m, uint32_t(hi >> bb), u, v, p);
}

// The height of a code: code itself, or min(code × Step, Top) when quantized.
inline uint32_t codeHeight(const uint8_t* payload, uint32_t quantized, uint32_t code) {
    if (!quantized) return code;
    const uint64_t value = uint64_t(code) * headerWord(payload, block_header::Step);
    return uint32_t(std::min<uint64_t>(value, headerWord(payload, block_header::Top)));
}

// The hot path of heightfieldSample for codec 4 on a validated payload.
inline uint32_t blockSample(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t lx,
                            uint32_t ly) {
    const BlockInfo info = BlockInfo::unpack(headerWord(payload, block_header::Layout_Info));
    const uint32_t strides = headerWord(payload, block_header::Strides);
    const uint32_t groupStride = strides & 0xFFFFu, D = strides >> 16;
    const uint32_t p = rec.param, B = 1u << p;
    const uint32_t bx = lx >> p, by = ly >> p, u = lx & (B - 1), v = ly & (B - 1);
    const uint64_t recWord = groupRecordWord(payload, info.quantized, info.groupLog2, groupStride, bx, by);
    const uint32_t groupOffset = loadLe32(payload + 4 * recWord);
    const BlockDescriptor d = unpackDescriptor(
        readBits(payload, (recWord + 1) * 32 + uint64_t(bx & ((1u << info.groupLog2) - 1)) * D, D), info);
    uint32_t pw, ph;
    const uint32_t idx = cellRank(payload, w, p, bx, by, u, v, pw, ph);
    const uint64_t bit = uint64_t(groupOffset) * 32 + uint64_t(B * ph) * d.prefix + uint64_t(idx) * d.width;
    uint32_t code = rec.base + uint32_t(readBits(payload, bit, d.width));
    if (info.hasAnchors) {
        // Both predictions, selected without a branch: the anchor reads overlap the
        // residual read.
        const uint32_t pred = anchorPrediction(payload, info.baseBits, w, p, bx, by, u, v);
        const uint32_t sel = 0u - d.mode;  // all ones for bilinear
        code += (pred & sel) + (d.base ^ sel) + d.mode;  // bilinear: pred - base; minimum: base
    } else {
        code += d.base;
    }
    return codeHeight(payload, info.quantized, code);
}

// Out-of-line parts (block_codec.cpp).

// Encodes `codes` (w * h values >= codeBase) with blocks of 2^log2Block; step > 1 marks
// the codes as quantisation indices (height = min(code × step, top)). Appends the payload.
Status blockEncode(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t log2Block, uint32_t codeBase,
                   uint32_t step, uint32_t top, std::vector<uint8_t>& out);
// blockEncode with the block size (blockSize, or 4, 8 and 16 where it is 0) whose payload
// is smallest, ties to the smaller; the sizes come from the plans and only that payload is
// written. Sets log2Block; fails as the last size tried where none can be encoded.
Status blockEncodeSmallest(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t blockSize,
                           uint32_t codeBase, uint32_t step, uint32_t top, std::vector<uint8_t>& out,
                           uint32_t& log2Block);
// Full validation (see validateHeightfield); fills stats when given.
Status blockValidate(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                     uint32_t h, HeightfieldPayloadStats* stats);
// Decodes rectangle r of a validated payload block by block (sequential reads).
void blockDecodeRect(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t h,
                     const layout::Rect& r, uint32_t* out);
// Worst-case payload bytes of the block codec with blocks of 2^log2Block.
uint64_t blockEncodeBound(uint32_t w, uint32_t h, uint32_t log2Block);

}  // namespace detail
}  // namespace qs
