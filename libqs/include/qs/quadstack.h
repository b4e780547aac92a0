// QuadStack — the data structure, its build and its queries (paper §5, §6.1).
//
// A QuadStack is a quadtree over the w × h plane whose nodes hold (partial) gstacks:
// ordered intervals, each terminal (an attribute) or a wildcard resolved by a child,
// each with a heightfield giving its top. Its storage is a handful of flat arrays
// (layout.h) that are also the sections of a .qs file, so a QuadStack built in memory
// and one mapped from a file are the same object and answer queries the same way.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "qs/attributes.h"
#include "qs/codec.h"
#include "qs/georef.h"
#include "qs/layout.h"
#include "qs/lossy.h"
#include "qs/sbr.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs {

// One non-empty run of a column: voxels z in [bottom, top) hold `value`.
struct ColumnRun {
    uint32_t value;
    uint32_t bottom;
    uint32_t top;
    bool operator==(const ColumnRun&) const = default;
};

// A box of voxels [x0, x1) × [y0, y1) × [z0, z1).
struct Box {
    uint32_t x0 = 0, y0 = 0, z0 = 0;
    uint32_t x1 = 0, y1 = 0, z1 = 0;
    Dims dims() const { return {x1 - x0, y1 - y0, z1 - z0}; }
};

// The arrays a QuadStack is made of. Spans point into storage owned by the QuadStack
// (vectors for a built one, a file mapping for a loaded one).
struct QuadStackSections {
    std::span<const layout::Node> nodes;                 // numNodes + 1 (sentinel)
    std::span<const layout::Interval> intervals;         // numIntervals
    std::span<const layout::HeightfieldRecord> heightfields;  // numHeightfields + 1
    std::span<const uint8_t> heightfieldData;            // payloads
    std::span<const uint32_t> palette;                   // palette index -> value
    std::span<const uint8_t> mipmaps;                    // optional min–max mipmaps (MIPS)
    // Format 1.1, feature Brick_Intervals (spec §15.3): both empty when the file has no
    // brick; else numBricks + 1 records (sentinel) and the payloads.
    std::span<const layout::BrickRecord> bricks;
    std::span<const uint8_t> brickData;
};

class QuadStack {
public:
    QuadStack() = default;

    const VolumeDesc& desc() const { return mDesc; }
    const Dims& dims() const { return mDesc.dims; }
    AttrType type() const { return mDesc.type; }
    std::optional<uint32_t> nodata() const { return mDesc.nodata; }
    const QuadStackSections& sections() const { return mSections; }

    uint64_t nodeCount() const { return mSections.nodes.empty() ? 0 : mSections.nodes.size() - 1; }
    uint64_t intervalCount() const { return mSections.intervals.size(); }
    uint64_t heightfieldCount() const {
        return mSections.heightfields.empty() ? 0 : mSections.heightfields.size() - 1;
    }

    // Optional content carried with the data (attribute table, georeference, JSON
    // metadata). Empty when absent.
    const AttributeTable& attributes() const { return mAttributes; }
    const std::optional<Georeference>& georef() const { return mGeoref; }
    const std::string& metadata() const { return mMetadata; }
    void setAttributes(AttributeTable table) { mAttributes = std::move(table); }
    void setGeoref(std::optional<Georeference> g) { mGeoref = std::move(g); }
    void setMetadata(std::string json) { mMetadata = std::move(json); }
    // Attaches a min–max mipmap section (see qs/mipmap.h); empty to drop it.
    void setMipmaps(std::vector<uint8_t> bytes);
    // Attaches bricks (records with their sentinel, and payloads); both empty to drop them.
    // Performs no validation; see validateStructure().
    void setBricks(std::vector<layout::BrickRecord> records, std::vector<uint8_t> data);
    uint64_t brickCount() const { return mSections.bricks.empty() ? 0 : mSections.bricks.size() - 1; }
    // The value of voxel (x, y, z) of the brick interval whose Attr is `attr`, in a node
    // whose rectangle is `rect`: PALT[brick voxel (x - x0, y - y0, z - z0)]. Safe on any
    // QuadStack that passed validateStructure: a voxel outside the brick, or a palette
    // index outside the palette (which full validation rejects), gives the nodata value
    // (0 without one).
    uint32_t brickValue(uint32_t attr, const layout::Rect& rect, uint32_t x, uint32_t y, uint32_t z) const;
    // Appends the runs of brick interval `attr` at column (x, y) for z in [z0, z1) to
    // out, merged with the last run and with each other where the values are equal.
    void appendBrickRuns(uint32_t attr, const layout::Rect& rect, uint32_t x, uint32_t y, uint32_t z0, uint32_t z1,
                         std::vector<ColumnRun>& out) const;

    // --- Queries (paper Alg. 2 with binary search over interval tops) -------------
    // Value of voxel (x, y, z). Precondition: inside dims. O(log n + log m).
    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const;
    // Checked variant: kOutOfRange outside the volume.
    Expected<uint32_t> sample(uint32_t x, uint32_t y, uint32_t z) const;

    // All non-empty runs of column (x, y), bottom-up ("virtual borehole"). Appends to out
    // after clearing it.
    Status column(uint32_t x, uint32_t y, std::vector<ColumnRun>& out) const;
    // Runs of column (x, y) restricted to z in [z0, z1), clipped. Precondition: in range.
    void columnRange(uint32_t x, uint32_t y, uint32_t z0, uint32_t z1, std::vector<ColumnRun>& out) const;

    // Dense decode of a box (x fastest within the box) into `out`, which must hold
    // box.dims().voxels() values of type(). threads = 0: all cores.
    Status decodeBoxInto(const Box& box, void* out, size_t outBytes, unsigned threads = 0) const;
    // decodeBox and decode allocate the result: above kDefaultDecodeLimitBytes (qs/stream.h)
    // they fail with kLimitExceeded; qs::decodeChecked takes another limit, decodeBands streams.
    Expected<Volume> decodeBox(const Box& box, unsigned threads = 0) const;
    Expected<Volume> decode(unsigned threads = 0) const;

    // Rectangle of every node (index i -> rect), computed by one traversal.
    std::vector<layout::Rect> nodeRects() const;
    // Depth of every node.
    std::vector<uint32_t> nodeDepths() const;

    // Total bytes of the core sections (tree, gstack table, heightfield directory and
    // data, palette, and the brick directory and data where present) as laid out in
    // memory: the size used for bpv.
    uint64_t coreBytes() const;
    // Words a heightfield record takes in the point query's derived index of heightfield
    // bounds (its bounds over the field and where its finest MIPS level lies).
    static constexpr uint32_t kBoundWords = 6;
    // Bytes of the point query's derived index of heightfield bounds: 24 per heightfield
    // record, and for records it decoded (no MIPS level for them) their 16 × 16 tiles' bounds,
    // 4 or 8 bytes a tile. Not in the file; built at the first query (or this call).
    uint64_t queryIndexBytes() const;

    // Builds from owned arrays (used by the builder and by tests that craft trees).
    // Performs no validation; see validateStructure().
    static QuadStack fromArrays(const VolumeDesc& desc, std::vector<layout::Node> nodes,
                                std::vector<layout::Interval> intervals,
                                std::vector<layout::HeightfieldRecord> heightfields,
                                std::vector<uint8_t> heightfieldData, std::vector<uint32_t> palette);
    // Wraps sections whose storage is kept alive by `backing` (e.g. a file mapping).
    static QuadStack fromSections(const VolumeDesc& desc, const QuadStackSections& sections,
                                  std::shared_ptr<const void> backing);

private:
    struct HeightBounds;
    uint32_t topAt(uint32_t interval, const layout::Rect* path, uint32_t x, uint32_t y) const;
    // Whether interval's top at column (x, y) is above z, deciding from the heightfield's
    // bounds where they suffice (bounds: heightBounds(), may be null without heightfields).
    bool topAbove(uint32_t interval, const layout::Rect* path, uint32_t x, uint32_t y, uint32_t z,
                  const HeightBounds* bounds) const;
    // Per heightfield record, the least and the greatest height over its domain and the
    // bounds over 16 × 16 footprints (its finest MIPS level, or tiles made while decoding it;
    // kBoundWords words a record, query.cpp): a derived index, not in the file, built once
    // at the first query that needs it (from the MIPS section where the QuadStack has one,
    // else by decoding every heightfield once). A gstack's tops ascend at every column, so where z is below
    // an interval's least top or at or above its greatest (over the field, then over the
    // texel of the column), the binary search decides that interval without sampling its
    // heightfield.
    const HeightBounds* heightBounds() const;
    void columnVisit(uint32_t node, uint32_t depth, layout::Rect* path, uint32_t x, uint32_t y,
                     uint32_t lo, uint32_t hi, std::vector<ColumnRun>& out) const;

    VolumeDesc mDesc;
    QuadStackSections mSections;
    std::shared_ptr<const void> mBacking;
    std::shared_ptr<const std::vector<uint8_t>> mOwnedMipmaps;
    std::shared_ptr<const void> mOwnedBricks;
    std::shared_ptr<HeightBounds> mHeightBounds;  // shared by copies: the sections are too
    AttributeTable mAttributes;
    std::optional<Georeference> mGeoref;
    std::string mMetadata;
};

// Checks everything a query relies on for memory safety, in O(nodes + intervals +
// heightfields): tree links forward and in range, each node reached once, children only
// where a rectangle can split, interval ranges, palette indices, heightfield
// references owned by an ancestor, codec ids and payload sizes. Queries on a QuadStack
// that passed never read out of bounds.
Status validateStructure(const QuadStack& qs, uint64_t maxNodes = UINT64_MAX);

// Checks the invariant (docs/ARCHITECTURE.md §2, format-spec §10) at every column: along
// the root-to-leaf path, the tops of the visited intervals are non-decreasing and the
// column is covered up to d, with no wildcard at a leaf. O(columns × (depth + m)).
// Reports the first violation.
Status validateInvariant(const QuadStack& qs, unsigned threads = 0);

// Bounds the work of validateInvariant by the size of what it checks. A column whose
// path reaches only inline tops is checked once per node rectangle, not per column; the
// remaining per-column work (columns under varying tops) may not exceed
// baseWork + maxWorkPerByte × (core section bytes), else kLimitExceeded: a
// file of a few hundred bytes cannot declare 2^36 columns of work. Real files need far
// less than the default (see format-spec §13); raise it for files that are trusted.
inline constexpr uint64_t kValidationBaseWork = uint64_t(1) << 24;
inline constexpr uint64_t kDefaultValidationWorkPerByte = 4096;
Status validateInvariant(const QuadStack& qs, unsigned threads, uint64_t maxWorkPerByte,
                         uint64_t baseWork = kValidationBaseWork);

// --- Field checks shared by the reader and every writer ----------------------------
// The reader's load checks (spec §11.1) and serialize() call the same functions, so a
// writer refuses exactly what a reader would reject, before anything is written. Each
// returns kInvalidArgument with a message naming the field (the reader reports kCorrupt).

// A nodata value must fit the attribute type.
Status checkNodata(std::optional<uint32_t> nodata, AttrType type);
// Attribute values fit the type and are strictly ascending (an AttributeTable keeps them so).
Status checkAttributeTable(const AttributeTable& table, AttrType type);
// Every entry of Voxel_To_Crs is finite and its last row is (0, 0, 0, 1).
Status checkGeoref(const Georeference& g);
// Dimensions (checkDims and the default reader limits of spec §13), nodata, attribute
// table and georeference of q: what serialize() checks before it writes a byte.
Status checkWritable(const QuadStack& q);

// --- Build (§5.3, §5.5) -----------------------------------------------------------

struct BuildOptions {
    unsigned threads = 0;           // 0: hardware concurrency
    bool merge = true;              // bottom-up merge of common intervals (§5.3)
    // During the merge, a gap between matched intervals that holds the same single
    // terminal in every child that has anything there (a pinch-out, an eroded or
    // onlapping unit) moves up as a terminal of zero thickness where it is absent,
    // instead of a wildcard. Same heightfield cost, fewer intervals and nodes.
    bool absorbPinchOuts = true;
    // When all children of a node are leaves, also consider one leaf with a common
    // supersequence of their sequences (zero thickness where a child lacks a symbol)
    // and keep whichever is estimated smaller. Helps volumes whose columns differ in
    // many small ways (particles, lenses); exact either way.
    bool collapseLeaves = true;
    // Matching of the children's attribute sequences: the exact (optimal) search is
    // used when the number of candidate match points is at most this; otherwise a
    // polynomial heuristic (progressive pairwise LCS) is used.
    uint32_t exactMaxMatchPoints = 512;
    uint32_t exactMaxLength = 48;   // sequences longer than this use the heuristic
    // After the build, replace a subtree by a leaf with one brick interval (its voxels
    // block-coded, format-spec/codec-brick.md) where that is smaller: for volumes, or
    // regions, that are not layered. Exact either way. A file with a brick is a format
    // 1.1 file (feature Brick_Intervals); without one, nothing changes.
    bool brickLeaves = true;
    // With brickLeaves: where at least 90 % of the columns have a sequence of values of
    // their own (on a plane of at least 128 × 128 columns), first build four sample windows
    // of 64 × 64 columns both ways; where a brick leaf is at least 1.5 times smaller than the
    // stacks in each, the QuadStack is one brick leaf at the root (with its flat slabs cut
    // out), built without the tree, in about half the time and memory. On the battery family
    // that is the QuadStack the tree gives; on noise with slabs a smaller one (the tree keeps
    // slabs at the root over four brick leaves). A heuristic (the windows stand for the
    // volume); false builds the tree always.
    bool earlyBricks = true;
    HfEncodeOptions heightfields;   // codec choice for the stored heightfields
    // Lossy transforms of the SBR before the build (qs/lossy.h); all 0: lossless. With
    // maxError > 0 the block codec stores quantisation indices (heightfields.quant* are
    // set by the build).
    LossyOptions lossy;
};

struct BuildStats {
    // Structure
    uint64_t columns = 0, voxels = 0;
    uint64_t sbrRuns = 0;             // runs in the SBR
    uint32_t maxRunsPerColumn = 0;
    uint64_t distinctSequences = 0;   // distinct column attribute sequences
    bool earlyBricks = false;         // one brick leaf without the tree (BuildOptions::earlyBricks)
    uint64_t nodes = 0, leaves = 0, emptyNodes = 0;
    uint32_t depth = 0;               // deepest node (root = 0)
    uint64_t intervals = 0, terminalIntervals = 0, wildcardIntervals = 0;
    uint64_t heightfields = 0;        // heightfield records (non-inline tops)
    uint64_t inlineTops = 0;          // tops stored inline in the interval (constant)
    uint64_t heightfieldSamples = 0;  // samples over all stored heightfields
    uint64_t paletteSize = 0;
    uint64_t bricks = 0, brickVoxels = 0;  // brick intervals (format 1.1) and the voxels of their bricks
    // Bricks by payload layout (codec-brick.md: 0 blocks, 1 packed, 2 block dictionary, 3 column runs).
    uint64_t brickLayoutCount[4] = {};
    // Matching (bottom-up merge)
    uint64_t mergesExact = 0, mergesHeuristic = 0, mergesWithoutMatch = 0;
    uint64_t matchedIntervals = 0;    // terminal intervals moved up (child copies)
    uint64_t absorbedGaps = 0;        // gaps moved up as zero-thickness terminals
    uint64_t collapsedNodes = 0;      // nodes whose leaf children were collapsed into them
    uint32_t longestMatchedSequence = 0;
    // Bytes per part (in memory = on disk section payloads)
    uint64_t treeBytes = 0, gstackBytes = 0, heightfieldDirBytes = 0, heightfieldDataBytes = 0,
             paletteBytes = 0, brickDirBytes = 0, brickDataBytes = 0;
    uint64_t rawHeightfieldBytes = 0;  // the same samples stored raw (16 or 32 bit)
    uint64_t totalBytes = 0;           // sum of the parts above (= QuadStack::coreBytes)
    // Stored heightfields per codec id (index = layout::HfCodec value; 0 unused) and, for
    // the block codec, per block size (index = log2 of the block size, 2..4).
    uint64_t codecCount[layout::kHfCodecSlots] = {};
    uint64_t blockSizeCount[5] = {};
    uint64_t mipmapBytes = 0;          // the optional MIPS section, when the caller builds it
    // Lossy builds: what the transforms did, measured against the input (lossy.lossy
    // is false for a lossless build).
    LossyReport lossy;
    double secondsLossy = 0;
    // Time per phase (seconds) and memory
    double secondsSbr = 0, secondsSequences = 0, secondsTree = 0, secondsEncode = 0,
           secondsTotal = 0;
    // Peak resident set of the process during the build, where the caller measures it
    // (the qs CLI, Python and the benchmarks: qs/bench/process_memory.h); the library
    // leaves process state alone and this 0.
    uint64_t peakMemoryBytes = 0;
    unsigned threads = 0;

    double bitsPerVoxel() const { return voxels ? double(totalBytes) * 8.0 / double(voxels) : 0.0; }
};

// The structural part of BuildStats (counts and bytes per part, no timings) computed
// from any QuadStack, e.g. one read from a file.
BuildStats summarize(const QuadStack& qs);

// Builds a QuadStack from a dense volume (builds the SBR first).
Expected<QuadStack> buildQuadStack(const VolumeView& volume, const BuildOptions& options = {},
                                   BuildStats* stats = nullptr);
// Builds from an existing SBR.
Expected<QuadStack> buildQuadStack(const Sbr& sbr, const BuildOptions& options = {},
                                   BuildStats* stats = nullptr);

}  // namespace qs
