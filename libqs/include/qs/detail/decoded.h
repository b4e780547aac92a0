// QuadStack — decoded copies of a QuadStack's heightfields and bricks, for the ray casters
// (CPU and GL), which read a height or a brick voxel on every step of every ray: a height
// of the block or Rice codec costs several dependent reads and bit extractions, a brick
// voxel a payload decode; a decoded copy costs one load. The copies hold the same heights
// and voxels, so an image rendered from them is the image rendered from the payloads.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "qs/layout.h"
#include "qs/quadstack.h"
#include "qs/status.h"

namespace qs::detail {

// A heightfield directory and data section in which every block- or Rice-coded field is
// stored raw: raw16 (base = 0) when the volume's depth is below 2^16, else raw32; the other
// records' payloads are copied unchanged. Records keep their index and depth, so the tree,
// the gstack table and the MIPS section work with it as they are.
struct DecodedHeightfields {
    std::vector<layout::HeightfieldRecord> directory;  // with the sentinel
    std::vector<uint8_t> data;
    uint64_t bytes() const { return directory.size() * sizeof(layout::HeightfieldRecord) + data.size(); }
};

// The bytes decodeHeightfields() would hold for q (directory and data).
uint64_t decodedHeightfieldBytes(const QuadStack& q);
// Decodes as above, in parallel; nullopt when q has no block- or Rice-coded field or the
// copy would hold more than `budget` bytes. Precondition: q passed validateStructure.
Expected<std::optional<DecodedHeightfields>> decodeHeightfields(const QuadStack& q, uint64_t budget,
                                                                unsigned threads);

// The rectangle of the node whose interval names each brick (spec §15.3: exactly one).
std::vector<layout::Rect> brickRects(const QuadStack& q);

// The voxels (palette indices) of brick b, whose node's rectangle is `rect`, into out
// (w × h × depth values): x fastest, then y, then z when zFastest is false; z fastest, then
// x, then y (each column's values consecutive) when it is true.
void decodeBrick(const QuadStack& q, uint64_t b, const layout::Rect& rect, bool zFastest, std::vector<uint32_t>& out);
// The largest index brick b holds (without decoding it whole: brick::largestValue).
uint32_t largestBrickIndex(const QuadStack& q, uint64_t b, const layout::Rect& rect);

}  // namespace qs::detail
