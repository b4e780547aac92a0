// Baseline "block444": a 4×4×4 block codec after Guthe & Goesele, "Variable length coding
// for GPU-based direct volume rendering" (VMV 2016), as the QuadStack paper (§7.2)
// describes it: the volume is cut into 4×4×4 blocks, each compressed independently with
// the approach that suits it best — constant, difference to the minimum/maximum,
// gradient, or Haar wavelet — with a per-block header and random access per block.
// Lossless.
//
// The original bit layout is not public; this is our own reimplementation from that
// description. The choices that are ours:
//
// * Header: one byte per block, mode in bits 7..6 and a 6-bit parameter in bits 5..0.
//   Block payloads are byte-aligned and variable-sized; the size of a payload follows
//   from its header byte and the attribute type alone. Random access: blocks are grouped
//   in runs of 16 (in block order: bx fastest, then by, then bz) with one byte offset per
//   group; a block's offset is its group's plus the sizes of the blocks before it in the
//   group (at most 15 table look-ups). Overhead: 1 byte per block + 4 (or 8) per group.
// * Edge blocks (where w, h or d is not a multiple of 4) are completed by repeating the
//   last voxel along each axis (clamping), which adds no new value to a block.
// * Modes (A = bytes per value of the attribute type, k = a bit width):
//   0 constant     all 64 values equal. Parameter < 63: the value itself, no payload;
//                  63: the value follows in A bytes.
//   1 min delta    payload: min (A bytes), then 64 residuals v − min of k bits (param = k,
//                  1 <= k <= 8A). "Difference to the minimum/maximum": with fixed-width
//                  residuals the difference to the maximum costs exactly the same, so we
//                  keep the minimum only.
//   2 gradient     a plane v ≈ base + gx·x + gy·y + gz·z over the block's local
//                  coordinates (0..3), slopes fitted by least squares and rounded, base
//                  the minimum so residuals are >= 0. Payload: base (signed, 2A bytes),
//                  gx, gy, gz (signed, A bytes each), 64 residuals of k bits (param = k,
//                  0 <= k <= 8A).
//   3 Haar         a two-level lossless integer 3D Haar transform (the S-transform,
//                  l = floor((a + b) / 2), h = a − b, along x, then y, then z, on each
//                  2×2×2 cell, then again on the eight cell averages). Payload: the DC
//                  (A bytes), then 7 level-2 details at w2 bits and 56 level-1 details at
//                  w1 bits, zigzag-coded (cell order x + 2y + 4z, sub-bands 1..7). The
//                  widths come from an 8-entry table per type (param = c1 << 3 | c2),
//                  the smallest entry not below the widest detail.
//   The smallest payload wins; ties go to the lower mode number.
// * Values and residuals inside a payload: little-endian; bit fields are packed LSB
//   first, field i of width k at bit i·k. Values of a block are in x-fastest order
//   (i = x + 4y + 16z).
//
// The codec functions below work on one block; the representation (block444.cpp)
// holds the arrays. Decoders read at most 8 bytes past a payload's last byte (64-bit bit
// field loads): the block data is followed by 8 zero bytes.
#pragma once

#include <cstdint>
#include <vector>

#include "qs/volume.h"

namespace qs::convert::detail::block444 {

enum class Mode : uint8_t { kConstant = 0, kMinDelta = 1, kGradient = 2, kHaar = 3 };

inline constexpr uint32_t kBlockVoxels = 64;
inline constexpr uint32_t kGroupBlocks = 16;
inline constexpr uint32_t kInlineConstants = 63;  // constant parameters 0..62 hold the value
inline constexpr uint32_t kPadBytes = 8;          // zero bytes after the block data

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

}  // namespace qs::convert::detail::block444
