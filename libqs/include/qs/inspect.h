// QuadStack — inspection of the stored heightfields: their domains, and the memory
// breakdown of the paper's Table 2 (tree + attributes, heightfields raw vs compressed,
// mipmaps) with the block codec's header share.
#pragma once

#include <cstdint>
#include <vector>

#include "qs/layout.h"
#include "qs/quadstack.h"
#include "qs/status.h"

namespace qs {

// The domain of every heightfield record: the rectangle of the node that owns it (the
// ancestor at the record's depth of any node referring to it). An unreferenced record
// gets an empty rectangle (w = h = 0). Precondition: q passed validateStructure.
std::vector<layout::Rect> heightfieldDomains(const QuadStack& q);

struct SizeBreakdown {
    // Tree + attributes (Table 2, "Attributes"): the quadtree, the gstack table and the
    // palette.
    uint64_t tree = 0, gstacks = 0, palette = 0;
    uint64_t treeAndAttributes() const { return tree + gstacks + palette; }
    // Heightfields: the same samples stored raw (16-bit when d < 2^16, else 32-bit), and
    // as stored: the directory plus the payloads, split by what the bytes hold.
    uint64_t samples = 0;
    uint64_t heightfieldsRaw = 0;
    uint64_t directory = 0;
    uint64_t blockHeaders = 0;    // block: fixed headers and group records
    uint64_t blockAnchors = 0;    // block: bilinear anchor grids
    uint64_t blockResiduals = 0;  // block: packed residuals
    uint64_t rawSamples = 0;      // raw16 / raw32 payload samples
    uint64_t padding = 0;         // block guards, raw16 padding
    uint64_t payloads = 0;        // the heightfield data section
    uint64_t heightfieldsCompressed() const { return directory + payloads; }
    uint64_t codecCount[layout::kHfCodecSlots] = {};  // records per codecSlot() of their id
    uint64_t blockSizeCount[5] = {};  // block records per log2 of the block size (2..4)
    uint64_t blocks = 0, blocksBilinear = 0, blocksFlat = 0;
    // Bricks (format 1.1, Brick_Intervals): the brick directory and data; 0 without them.
    uint64_t bricks = 0;
    // Min–max mipmaps (the optional MIPS section; 0 when absent).
    uint64_t mipmaps = 0;
    // Total of the parts above (the sections other than attribute table, georeference and
    // metadata, without file header and alignment).
    uint64_t total() const { return treeAndAttributes() + heightfieldsCompressed() + bricks + mipmaps; }
};

// The breakdown of q (validates every payload it analyses).
Expected<SizeBreakdown> sizeBreakdown(const QuadStack& q);

}  // namespace qs
