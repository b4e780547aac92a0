// QuadStack — the brick codec: a w × h × d grid of values in 4 × 4 × 4 blocks, each
// block coded on its own with a one-byte header, after Guthe & Goesele, "Variable length
// coding for GPU-based direct volume rendering" (VMV 2016), as the QuadStack paper (§7.2)
// describes it, or in two other payload layouts (packed values, a block dictionary).
// Lossless, random access to a voxel. Normative description: format-spec/codec-brick.md.
// It codes the brick intervals of format 1.1 (feature Brick_Intervals, values are palette
// indices, every layout) and the block444 baseline (values are the volume's values, the
// block layout only), so that a block-layout brick over the whole volume is exactly a
// block444 payload.
//
//   brick payload, Layout 0 (blocks; arrays start at multiples of 8)
//   +------------------+-------------------+----------------------+-------------------+------+
//   | Num_Blocks (u64) | Headers           | Group_Offsets        | Block_Data        | zero |
//   | Offset_Bytes(u8) | 1 byte per block  | (groups + 1) × 4|8   | payloads in block | pad  |
//   | Layout = 0, zero |                   | last = data size     | order, 8 zero B   | to 8 |
//   +------------------+-------------------+----------------------+-------------------+------+
//
//   Layout 1 (packed): the 16-byte header (Bits at byte 10), then every voxel of the grid at
//   Bits bits, x fastest, then 8 zero bytes and padding: no block headers, no offsets.
//
//   Layout 2 (block dictionary): the 16-byte header (Offset_Bytes, Index_Bits at byte 10,
//   Num_Entries at byte 12), one Index_Bits-bit entry index per block, Entry_Offsets
//   ((entries + 1) × 4|8), then the distinct blocks, each its header byte and payload, in
//   order of first use, 8 zero bytes and padding. A block is index → offset → entry.
//
//   Layout 3 (column runs): the 16-byte header (Offset_Bytes, Value_Bits at byte 10,
//   Top_Bits at 11, Count_Bits at 12), the run count of every column at Count_Bits bits,
//   Group_Offsets (the first run of every 16 columns, (groups + 1) × 4|8), then every
//   column's runs bottom to top, each its value (Value_Bits) and its last z (Top_Bits)
//   in one field, 8 zero bytes and padding. A voxel is a count sum and a binary search
//   over its column's runs: the layout of data whose columns hold long runs (an SBR).
//
// The encoder sizes every layout exactly and writes the smallest (ties to the lower
// Layout): packed wins on noise (about Bits bits per voxel), the dictionary on repetitive
// data (a few bits per block), column runs on data of long runs along z.
//
// Blocks are in order bx fastest, then by, then bz; a group is 16 consecutive blocks.
// A block's payload starts at its group's offset plus the sizes of the blocks before it
// in the group (at most 15 table look-ups); a payload's size follows from its header byte
// and the value type alone. Edge blocks (w, h or d not a multiple of 4) are completed by
// repeating the last voxel along each axis, which adds no new value to a block.
//
// Header byte: mode in bits 7..6, a 6-bit parameter in bits 5..0 (A = bytes per value,
// k = a bit width):
//   0 constant   all 64 values equal; parameter < 63: the value itself, no payload;
//                63: the value follows in A bytes.
//   1 min delta  min (A bytes), then 64 residuals v − min of k bits (1 <= k <= 8A).
//   2 gradient   a plane base + gx·x + gy·y + gz·z over the block's coordinates (0..3),
//                slopes fitted by least squares and rounded, base the minimum residual:
//                base (signed, 2A bytes), gx, gy, gz (signed, A bytes each), 64 residuals
//                of k bits (0 <= k <= 8A).
//   3 Haar       a two-level lossless integer 3D Haar transform (the S-transform) on
//                2 × 2 × 2 cells, then on the cell averages: DC (A bytes), 7 level-2
//                details at w2 bits, 56 level-1 details at w1 bits, zigzag-coded; the
//                parameter is c1 << 3 | c2, codes into an 8-entry width table per type.
// The smallest payload wins; ties go to the lower mode. Values in a block are in
// x-fastest order (i = x + 4y + 16z); bit fields are packed LSB first.
//
// Safety: checkBrick() validates a payload completely (sizes, headers, offsets, indices,
// padding); after it succeeds every BrickView query reads inside the payload, whatever the
// values. Decoders read at most 8 bytes past a bit field's or a block's last byte, which the
// 8 zero bytes after the data cover.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "qs/status.h"
#include "qs/volume.h"

namespace qs::detail::brick {

enum class Mode : uint8_t { kConstant = 0, kMinDelta = 1, kGradient = 2, kHaar = 3 };

inline constexpr uint32_t kBlockVoxels = 64;
inline constexpr uint32_t kGroupBlocks = 16;
inline constexpr uint32_t kInlineConstants = 63;  // constant parameters 0..62 hold the value
inline constexpr uint32_t kPadBytes = 8;          // zero bytes after the block data
inline constexpr uint32_t kHeaderBytes = 16;      // Num_Blocks, Offset_Bytes, Layout, ...

// The Layout byte (offset 9) of a brick payload.
enum class PayloadLayout : uint8_t { kBlocks = 0, kPacked = 1, kDictionary = 2, kColumnRuns = 3 };
inline constexpr uint32_t kLayoutCount = 4;
// Sets of layouts an encoder may choose from: bit L stands for layout L.
inline constexpr uint32_t kAllLayouts = (1u << kLayoutCount) - 1;
inline constexpr uint32_t kBlocksOnly = 1u << uint32_t(PayloadLayout::kBlocks);

inline Mode modeOf(uint8_t header) { return Mode(header >> 6); }
inline uint32_t paramOf(uint8_t header) { return header & 63u; }
inline uint8_t makeHeader(Mode m, uint32_t param) { return uint8_t(uint32_t(m) << 6 | (param & 63u)); }

// Payload size in bytes of every header byte for a type; kInvalidSize where the header
// is not valid for that type.
inline constexpr uint16_t kInvalidSize = 0xFFFF;
struct SizeTable {
    uint16_t size[256];
};
const SizeTable& sizeTable(AttrType type);

// Width in bits of Haar width code c (0..7) for a type.
uint32_t haarWidth(AttrType type, uint32_t code);

// Encodes one block of 64 values (each within the type's range, x fastest), appends its
// payload to `out` and returns its header byte.
uint8_t encodeBlock(const uint32_t (&values)[kBlockVoxels], AttrType type, std::vector<uint8_t>& out);

// Decodes the 64 values of a block. `payload` must have sizeTable(type).size[header] + 8
// readable bytes; the header must be valid for the type.
void decodeBlock(uint8_t header, const uint8_t* payload, AttrType type, uint32_t (&values)[kBlockVoxels]);

// Value i (x + 4y + 16z) of a block; same preconditions as decodeBlock.
uint32_t sampleBlock(uint8_t header, const uint8_t* payload, AttrType type, uint32_t i);

// Extent of a brick in voxels; each of w, h, d at least 1.
struct BrickDims {
    uint32_t w = 0, h = 0, d = 0;
    uint32_t nbx() const { return (w + 3) / 4; }
    uint32_t nby() const { return (h + 3) / 4; }
    uint32_t nbz() const { return (d + 3) / 4; }
    uint64_t blocks() const { return uint64_t(nbx()) * nby() * nbz(); }
};

// Offsets of the arrays of a Layout 0 payload whose Block_Data holds dataSize bytes.
struct Layout {
    uint64_t blocks = 0, groups = 0;
    uint32_t offsetBytes = 4;  // 4 when dataSize < 2^32, else 8
    uint64_t headers = kHeaderBytes, groupOffsets = 0, data = 0, dataSize = 0, total = 0;
};
Layout layoutFor(const BrickDims& dims, uint64_t dataSize);  // .total: the payload's size

// Size in bytes of a Layout 1 payload of `bits` bits per voxel (0 <= bits <= 32);
// UINT64_MAX where the grid's bits do not fit 64 bits.
uint64_t packedSize(const BrickDims& dims, uint32_t bits);

// Offsets of the arrays of a Layout 2 payload of `entries` distinct blocks (at least 1)
// whose Entry_Data (each entry's header byte and payload) holds entryDataSize bytes.
struct DictionaryLayout {
    uint64_t blocks = 0, entries = 0;
    uint32_t indexBits = 0;    // bit width of entries − 1
    uint32_t offsetBytes = 4;  // 4 when entryDataSize < 2^32, else 8
    uint64_t indices = kHeaderBytes, entryOffsets = 0, data = 0, dataSize = 0, total = 0;
};
DictionaryLayout dictionaryLayoutFor(const BrickDims& dims, uint64_t entries, uint64_t entryDataSize);

// Offsets of the arrays of a Layout 3 payload: `runs` runs over the grid's columns, each
// field valueBits + topBits bits, the run counts at countBits bits.
struct RunsLayout {
    uint64_t columns = 0, groups = 0, runs = 0;
    uint32_t valueBits = 0, topBits = 0, countBits = 0;
    uint32_t offsetBytes = 4;  // 4 when runs < 2^32, else 8
    uint64_t counts = kHeaderBytes, groupOffsets = 0, data = 0, total = 0;
    uint32_t runBits() const { return valueBits + topBits; }
};
// Most bits of a run field: a reader loads a field with one 8-byte read.
inline constexpr uint32_t kMaxRunBits = 57;
RunsLayout runsLayoutFor(const BrickDims& dims, uint32_t valueBits, uint32_t countBits, uint64_t runs);

// Fills the 64 values of block (bx, by, bz), edge voxels clamped (x fastest). Must be
// safe to call from several threads at once.
using BlockGather = std::function<void(uint32_t bx, uint32_t by, uint32_t bz, uint32_t (&values)[kBlockVoxels])>;

// One run of a column: its value and its last z (the run ends at lastZ, inclusive).
struct Run {
    uint32_t value = 0, lastZ = 0;
};
// Replaces `runs` with the runs of column (x, y) of the grid, bottom to top: adjacent
// runs differ in value and the last ends at d − 1. Safe from several threads at once.
using ColumnGather = std::function<void(uint32_t x, uint32_t y, std::vector<Run>& runs)>;

// Encodes a brick: the payload of format-spec/codec-brick.md, `threads` workers (0: all),
// in the smallest of the layouts in `layouts` (bit L: layout L; ties to the lower number).
// The file format's writer uses kAllLayouts; the block444 baseline kBlocksOnly. Layout 3
// reads the columns from `columns` where given (faster), else from the blocks.
// Errors: kOutOfMemory.
// With every layout allowed, layoutSizes (where given) receives the payload size that each
// layout alone would give (the block codes' where that layout cannot hold the brick).
Status encodeBrick(const BrickDims& dims, AttrType type, const BlockGather& gather, unsigned threads,
                   std::vector<uint8_t>& payload, uint32_t layouts = kAllLayouts, const ColumnGather* columns = nullptr,
                   std::array<uint64_t, kLayoutCount>* layoutSizes = nullptr);

// Checks that `payload` is a complete, canonical brick payload for these dims and type
// (codec-brick.md "Checks"). Errors: kTruncated (shorter than its own arrays), kCorrupt;
// the message starts with `what` and names the field and its offset.
Status checkBrick(std::span<const uint8_t> payload, const BrickDims& dims, AttrType type, const std::string& what);

// Random access to a brick payload that passed checkBrick (or that encodeBrick wrote), in
// any layout. Holds pointers into the payload, which must outlive it.
class BrickView {
public:
    BrickView() = default;
    BrickView(const uint8_t* payload, const BrickDims& dims, AttrType type);

    const BrickDims& dims() const { return mDims; }
    PayloadLayout layout() const { return mLayout; }
    uint64_t blockIndex(uint32_t bx, uint32_t by, uint32_t bz) const {
        return (uint64_t(bz) * mDims.nby() + by) * mDims.nbx() + bx;
    }
    // The header byte and the payload of a block: layouts 0 and 2 (packed and column-run
    // payloads have no block codes).
    uint8_t header(uint64_t block) const {
        return mLayout == PayloadLayout::kBlocks ? mHeaders[block] : mData[entryOffset(block)];
    }
    const uint8_t* blockData(uint64_t block) const;
    // Voxel (x, y, z) of the brick, 0 <= x < w, 0 <= y < h, 0 <= z < d.
    uint32_t sample(uint32_t x, uint32_t y, uint32_t z) const {
        if (mLayout == PayloadLayout::kPacked) return packedValue((uint64_t(z) * mDims.h + y) * mDims.w + x);
        if (mLayout == PayloadLayout::kColumnRuns) return runValue(x, y, z);
        const uint64_t b = blockIndex(x >> 2, y >> 2, z >> 2);
        return sampleBlock(header(b), blockData(b), mType, (x & 3) | (y & 3) << 2 | (z & 3) << 4);
    }
    // The 64 values of a block, edge voxels clamped as the encoder completes them.
    void decode(uint64_t block, uint32_t (&values)[kBlockVoxels]) const;
    // Replaces `out` with the runs of column (x, y) for z in [z0, z1), z0 < z1 <= d, bottom
    // to top, adjacent values different (lastZ in brick coordinates). Layout 3 walks its
    // runs: O(log runs + runs in the range); the others sample every voxel.
    void columnRuns(uint32_t x, uint32_t y, uint32_t z0, uint32_t z1, std::vector<Run>& out) const;
    AttrType type() const { return mType; }
    // Layout 1: Bits and the values (x fastest, Bits bits each).
    uint32_t packedBits() const { return mLayout == PayloadLayout::kPacked ? mBits : 0; }
    const uint8_t* packedData() const { return mFields; }

private:
    uint32_t packedValue(uint64_t voxel) const;
    uint32_t runValue(uint32_t x, uint32_t y, uint32_t z) const;  // layout 3
    // Layout 3: the first run of column c and the number of its runs.
    uint64_t firstRun(uint64_t column, uint64_t& count) const;
    uint64_t entryOffset(uint64_t block) const;  // layout 2: the block's entry in mData

    BrickDims mDims;
    AttrType mType = AttrType::kU8;
    PayloadLayout mLayout = PayloadLayout::kBlocks;
    uint32_t mOffsetBytes = 4;
    uint32_t mBits = 0;                   // layout 1: Bits; layout 2: Index_Bits; layout 3: Value_Bits
    uint32_t mTopBits = 0, mCountBits = 0;  // layout 3
    const uint8_t* mCounts = nullptr;       // layout 3: the run counts (mFields: the runs, mOffsets: Group_Offsets)
    const uint8_t* mHeaders = nullptr;    // layout 0: Headers
    const uint8_t* mOffsets = nullptr;    // layout 0: Group_Offsets; layout 2: Entry_Offsets
    const uint8_t* mFields = nullptr;     // layout 1: the values; layout 2: the indices
    const uint8_t* mData = nullptr;       // layout 0: Block_Data; layout 2: Entry_Data
    const SizeTable* mSizes = nullptr;
};

// The storage form of a brick (format 1.1 compact storage, quadstack-format.md §15.5):
// layout 1 with Bits the bit width of its largest value rounded up to a whole number of
// bytes (0 where every value is 0), each voxel's value in its own byte(s). A general-purpose
// compressor finds the repeats of a grid of whole bytes (rows and slices of voxels), which
// the bit-packed block codes hide; any reader decodes it, and a reader that loads it
// re-encodes it with encodeBrick (transcodeStoredBrick). Errors: kOutOfMemory.
Status encodeStoredBrick(const BrickView& brick, std::vector<uint8_t>& payload);
// Whether a payload may be in the storage form: layout 1 with Bits a positive multiple of
// 8 (a packed brick whose values need all its bits is also one: largestValue tells).
inline bool isStoredForm(const uint8_t* payload) {
    return payload[9] == uint8_t(PayloadLayout::kPacked) && payload[10] && payload[10] % 8 == 0;
}
// The largest value of a brick.
uint32_t largestValue(const BrickView& brick);
// The payload encodeBrick writes (kAllLayouts) for the voxels of `brick`, `threads` workers.
Status reencodeBrick(const BrickView& brick, unsigned threads, std::vector<uint8_t>& payload);

}  // namespace qs::detail::brick
