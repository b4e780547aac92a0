// Internal to the QuadStack builder (libqs/src/build/): the build-time tree and the
// steps of buildQuadStack (build.cpp), in pipeline order. Not installed.
//
//   sequences.cpp  palette and sequence ids of the SBR's columns
//   tree.cpp       subdivision and bottom-up merge into a tree of BNodes
//   layout.cpp     breadth-first node layout, gstacks, the heightfields to store
//   encode.cpp     heightfield encoding (in parallel) and concatenation
//   bricks.cpp     brick leaves where they are smaller than subtrees (format 1.1)
//   stats.cpp      BuildStats from the steps' results
#pragma once

#include <optional>

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <vector>

#include "qs/quadstack.h"

namespace qs::build_detail {

using layout::Rect;
using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct BNode;

// A heightfield under construction: samples over its owner's rectangle. Once its
// values are known to equal (a quadrant of) an ancestor's heightfield, it is an alias.
struct BuildHf {
    std::vector<uint32_t> data;
    BuildHf* alias = nullptr;
    const BNode* owner = nullptr;
    uint32_t topWord = 0;  // the Interval::top it was emitted as
    bool emitted = false;
};

constexpr uint32_t kNoRun = UINT32_MAX;

// An interval's top is one of: a built heightfield (hf), the tops of SBR run `run` of the
// columns of the leaf that holds the interval (no copy is made: a leaf's own tops are
// read from the SBR when they are packed or encoded), or d (neither).
struct BInterval {
    uint32_t attr;             // palette index or kWildcard
    uint32_t run = kNoRun;     // leaf intervals: index of the run in the leaf's sequence
    BuildHf* hf = nullptr;
};

struct BNode {
    Rect rect{};
    uint32_t depth = 0;
    uint32_t nChildren = 0;
    std::array<BNode*, 4> child{};
    std::vector<BInterval> gstack;  // empty on a non-leaf: no common intervals
};

struct Arena {
    std::deque<BNode> nodes;
    std::deque<BuildHf> hfs;
    uint64_t mergesExact = 0, mergesHeuristic = 0, mergesWithoutMatch = 0, matched = 0, absorbed = 0, collapsed = 0;
    uint32_t longestMatched = 0;

    BNode* newNode(const Rect& r, uint32_t depth) {
        BNode& n = nodes.emplace_back();
        n.rect = r;
        n.depth = depth;
        return &n;
    }
    BuildHf* newHf(const BNode* owner) {
        BuildHf& h = hfs.emplace_back();
        h.owner = owner;
        h.data.resize(size_t(owner->rect.area()));
        return &h;
    }
};

// The heightfield h stands for: the end of its alias chain (with path compression).
BuildHf* resolve(BuildHf* h);

// --- sequences.cpp -----------------------------------------------------------------

// Palette: the distinct attribute values, ascending.
std::vector<uint32_t> buildPalette(const Sbr& sbr, unsigned threads);

// Sequence ids: equal attribute sequences get equal ids (exact, hash-accelerated);
// representative[id] is a column having sequence id.
void buildSequenceIds(const Sbr& sbr, unsigned threads, std::vector<uint32_t>& seqOfColumn,
                      std::vector<uint32_t>& representative);

// --- tree.cpp ----------------------------------------------------------------------

// Subdivision and merge (paper §5.3, §5.5). The arenas own every node and heightfield of
// the tree (top holds those above the parallel frontier); returns the root.
BNode* buildTree(const Sbr& sbr, const BuildOptions& options, std::vector<uint32_t> seqOfColumn,
                 std::vector<uint32_t> representative, std::vector<uint32_t> palette, Arena& top,
                 std::vector<std::unique_ptr<Arena>>& arenas);

// --- layout.cpp --------------------------------------------------------------------

// A stored heightfield: a built one, or a leaf's own tops, read from the SBR when they are
// needed (no copy is held).
struct StoredHf {
    const std::vector<uint32_t>* data = nullptr;  // a built heightfield's samples over rect, or
    uint32_t run = kNoRun;                          // the tops of SBR run `run` of the leaf's columns (rect)
    Rect rect{};                                    // neither: the shared top-d record
    uint32_t depth = 0;
    // The samples over rect (empty for the top-d record), into `buffer` where read from the SBR.
    std::span<const uint32_t> samples(const Sbr& sbr, std::vector<uint32_t>& buffer) const;
};

struct TreeLayout {
    std::vector<layout::Node> nodes;  // with the sentinel
    std::vector<layout::Interval> intervals;
    std::vector<StoredHf> stored;  // in first-reference order
};

// Layout: breadth-first, children contiguous; heightfields in first-use order. Counts
// leaves, empty nodes, depth and intervals into st. Frees each node's gstack once it is laid
// out (the heightfields stay: stored refers to them).
Status layoutTree(const Sbr& sbr, BNode* root, TreeLayout& out, BuildStats& st);

// --- encode.cpp --------------------------------------------------------------------

struct EncodedHeightfields {
    std::vector<layout::HeightfieldRecord> records;  // with the sentinel
    std::vector<uint8_t> data;
};

// Encodes the stored heightfields in parallel (a leaf's tops read from sbr as each is
// encoded), then concatenates them; counts codecs and samples into st.
Status encodeHeightfields(const Sbr& sbr, const std::vector<StoredHf>& stored, const BuildOptions& options,
                          EncodedHeightfields& out, BuildStats& st);

// --- bricks.cpp --------------------------------------------------------------------

// The z range [lo[i], hi[i]) that node i of the layout is asked for, over all its columns
// (empty: lo >= hi). Read from the layout's heightfields before encodeHeightfields frees them.
struct VisitedRanges {
    std::vector<uint32_t> lo, hi;
};
VisitedRanges visitedRanges(const Sbr& sbr, const TreeLayout& tree, unsigned threads);

// The last step (format 1.1, Brick_Intervals): subtrees replaced by brick leaves where
// that is smaller; q unchanged where no brick pays for the sections it needs. palette:
// q's palette (ascending values), sbr: the volume q was built from, visited: the ranges of
// q's tree (its nodes in the layout's order).
Expected<QuadStack> addBrickLeaves(QuadStack q, const Sbr& sbr, const std::vector<uint32_t>& palette,
                                   const VisitedRanges& visited, unsigned threads);
// The early give-up on stacks: where nearly every column has its own sequence of values and
// a brick leaf wins by a margin over stacks in four sample windows, the QuadStack of one
// brick leaf at the root (bestLeaf over the whole volume), without building the tree; else
// nothing.
Expected<std::optional<QuadStack>> brickRootIfNotLayered(const Sbr& sbr, const std::vector<uint32_t>& palette,
                                                         uint64_t distinctSequences, const BuildOptions& options);
// Counts and byte sizes of the structure of q (after addBrickLeaves).
void addStructureStats(const QuadStack& q, BuildStats& st);

// --- stats.cpp ---------------------------------------------------------------------

// The merge counters of every arena.
void addMergeStats(const std::vector<std::unique_ptr<Arena>>& arenas, BuildStats& st);
// Counts and byte sizes of the sections.
void addSizeStats(const TreeLayout& tree, const EncodedHeightfields& hfs, size_t paletteSize, BuildStats& st);

}  // namespace qs::build_detail
