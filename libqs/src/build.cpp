// QuadStack construction (paper §5.3 and §5.5).
//
// 1. SBR of the volume (sbr.cpp).
// 2. Every column's attribute sequence gets an id (equal sequences, equal ids; exact
//    comparison behind a hash), and the attribute values a palette index.
// 3. One post-order traversal of the implicit quadtree does the top-down subdivision
//    and the bottom-up merge at once: a rectangle whose columns all share a sequence id
//    is uniform and becomes (part of) a leaf; at the first non-uniform rectangle the
//    uniform children are materialised as leaves (gstacks straight from the SBR) and
//    the children's gstacks are merged: the optimal common subsequence of terminal
//    attributes moves up (matching.cpp), gaps become wildcards, and the children keep
//    only what was not moved (partial gstacks, §5.5). The moved intervals' heightfields
//    are the packing of the children's quadrants (§5.2).
// 4. Every interval's top refers to exactly one stored heightfield: the top of the last
//    child interval under a wildcard equals that wildcard's top, so it refers to the
//    parent's heightfield (owned by the ancestor, addressed by its depth) instead of
//    storing a copy. Constant tops are stored inline in the interval.
// 5. Nodes are laid out breadth-first with contiguous children, heightfields are encoded
//    (codec.cpp) in first-reference order: the output does not depend on thread count.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <deque>
#include <fstream>
#include <memory>
#include <string>
#include <xxhash.h>

#include "qs/detail/matching.h"
#include "qs/detail/parallel.h"
#include "qs/quadstack.h"

namespace qs {

namespace {

using layout::Rect;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// --- process memory -----------------------------------------------------------------

void resetPeakRss() {
    std::ofstream f("/proc/self/clear_refs");
    if (f) f << "5";
}

uint64_t peakRssBytes() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
    return 0;
}

// --- build-time structures ----------------------------------------------------------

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

struct BInterval {
    uint32_t attr;  // palette index or kWildcard
    BuildHf* hf;    // nullptr: the top is d (the top of the whole column)
};

struct BNode {
    Rect rect;
    uint32_t depth = 0;
    uint32_t nChildren = 0;
    std::array<BNode*, 4> child{};
    std::vector<BInterval> gstack;  // empty on a non-leaf: no common intervals
};

struct Arena {
    std::deque<BNode> nodes;
    std::deque<BuildHf> hfs;
    uint64_t mergesExact = 0, mergesHeuristic = 0, mergesWithoutMatch = 0, matched = 0, absorbed = 0;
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

BuildHf* resolve(BuildHf* h) {
    BuildHf* root = h;
    while (root && root->alias) root = root->alias;
    while (h && h->alias && h->alias != root) {  // path compression
        BuildHf* next = h->alias;
        h->alias = root;
        h = next;
    }
    return root;
}

void makeAlias(BuildHf* h, BuildHf* target) {
    if (!h || !target || h == target) return;
    h->alias = target;
    std::vector<uint32_t>().swap(h->data);
}

// Value source for one child's quadrant when packing a parent heightfield.
struct Source {
    const BuildHf* hf = nullptr;  // samples over the child's rect, or
    uint32_t constant = 0;        // a constant when hf is null
};

void packQuadrant(BuildHf* dst, const Rect& parent, const Rect& child, const Source& src) {
    for (uint32_t y = 0; y < child.h; ++y) {
        uint32_t* out = dst->data.data() + size_t(child.y0 - parent.y0 + y) * parent.w + (child.x0 - parent.x0);
        if (src.hf) {
            std::memcpy(out, src.hf->data.data() + size_t(y) * child.w, child.w * sizeof(uint32_t));
        } else {
            std::fill(out, out + child.w, src.constant);
        }
    }
}

class Builder {
public:
    Builder(const Sbr& sbr, const BuildOptions& options, std::vector<uint32_t> seqOfColumn,
            std::vector<uint32_t> seqRepresentative, std::vector<uint32_t> palette)
        : mSbr(sbr),
          mOptions(options),
          mSeqOfColumn(std::move(seqOfColumn)),
          mSeqRep(std::move(seqRepresentative)),
          mPalette(std::move(palette)) {
        mMatch.exactMaxMatchPoints = options.exactMaxMatchPoints;
        mMatch.exactMaxLength = options.exactMaxLength;
        if (sbr.type() != AttrType::kU32) {
            mLut.assign(size_t(attrMaxValue(sbr.type())) + 1, 0);
            for (uint32_t i = 0; i < mPalette.size(); ++i) mLut[mPalette[i]] = i;
        }
    }

    // Builds the tree; returns the root.
    BNode* run(Arena& top, std::vector<std::unique_ptr<Arena>>& arenas) {
        const Dims& dims = mSbr.dims();
        const Rect root{0, 0, dims.w, dims.h};
        // Frontier for parallel work: the rectangles at depth kParallelDepth.
        std::vector<std::pair<Rect, uint32_t>> frontier;
        collectFrontier(root, 0, frontier);
        mFrontierResults.resize(frontier.size());
        arenas.clear();
        for (size_t i = 0; i < frontier.size(); ++i) arenas.push_back(std::make_unique<Arena>());
        detail::parallelFor(frontier.size(), mOptions.threads, [&](uint64_t i) {
            mFrontierResults[i] = process(frontier[i].first, frontier[i].second, *arenas[i], false);
        });
        mFrontierCursor = 0;
        Result r = process(root, 0, top, true);
        if (r.node) return r.node;
        return makeLeaf(root, 0, r.uniform, top);
    }

private:
    static constexpr uint32_t kParallelDepth = 3;

    struct Result {
        int64_t uniform = -1;  // the common sequence id, or -1
        BNode* node = nullptr;
    };

    void collectFrontier(const Rect& r, uint32_t depth, std::vector<std::pair<Rect, uint32_t>>& out) const {
        if (depth == kParallelDepth) {
            out.emplace_back(r, depth);
            return;
        }
        const uint32_t n = layout::childCount(r);
        for (uint32_t i = 0; i < n; ++i) collectFrontier(layout::childRect(r, i), depth + 1, out);
    }

    Result process(const Rect& r, uint32_t depth, Arena& arena, bool useFrontier) {
        if (useFrontier && depth == kParallelDepth) return mFrontierResults[mFrontierCursor++];
        const uint32_t n = layout::childCount(r);
        if (n == 0) return {int64_t(mSeqOfColumn[mSbr.columnIndex(r.x0, r.y0)]), nullptr};
        std::array<Result, 4> res;
        bool uniform = true;
        for (uint32_t i = 0; i < n; ++i) {
            res[i] = process(layout::childRect(r, i), depth + 1, arena, useFrontier);
            uniform &= res[i].uniform >= 0 && res[i].uniform == res[0].uniform;
        }
        if (uniform) return {res[0].uniform, nullptr};
        BNode* node = arena.newNode(r, depth);
        node->nChildren = n;
        for (uint32_t i = 0; i < n; ++i)
            node->child[i] = res[i].node ? res[i].node
                                         : makeLeaf(layout::childRect(r, i), depth + 1, res[i].uniform, arena);
        if (mOptions.merge) merge(node, arena);
        return {-1, node};
    }

    uint32_t paletteIndex(uint32_t value) const {
        if (!mLut.empty()) return mLut[value];
        return uint32_t(std::lower_bound(mPalette.begin(), mPalette.end(), value) - mPalette.begin());
    }

    BNode* makeLeaf(const Rect& r, uint32_t depth, int64_t seq, Arena& arena) {
        BNode* leaf = arena.newNode(r, depth);
        const uint64_t rep = mSeqRep[size_t(seq)];
        const auto attrs = mSbr.attrs(rep);
        const uint32_t m = uint32_t(attrs.size());
        leaf->gstack.resize(m);
        for (uint32_t k = 0; k < m; ++k) {
            leaf->gstack[k].attr = paletteIndex(attrs[k]);
            leaf->gstack[k].hf = k + 1 < m ? arena.newHf(leaf) : nullptr;
        }
        for (uint32_t y = 0; y < r.h; ++y)
            for (uint32_t x = 0; x < r.w; ++x) {
                const auto tops = mSbr.tops(mSbr.columnIndex(r.x0 + x, r.y0 + y));
                const size_t i = size_t(y) * r.w + x;
                for (uint32_t k = 0; k + 1 < m; ++k) leaf->gstack[k].hf->data[i] = tops[k];
            }
        return leaf;
    }

    // One interval of the parent's new gstack: a terminal moved up (with, per child,
    // the position it comes from or kAbsent where the child lacks it and it has zero
    // thickness) or a wildcard over a gap (per child, the range [from, to) it covers).
    static constexpr uint32_t kAbsent = UINT32_MAX;
    struct Slot {
        bool wildcard = false;
        uint32_t attr = 0;
        std::array<uint32_t, 4> pos{};   // terminal: child position or kAbsent
        std::array<uint32_t, 4> from{};  // both: child positions consumed before this slot
        std::array<uint32_t, 4> to{};    // wildcard: end of the gap
    };

    // Bottom-up merge of node's children (Alg. 1 generalised to 2 or 4 children).
    void merge(BNode* node, Arena& arena) {
        const uint32_t k = node->nChildren;
        std::array<std::vector<uint32_t>, 4> symbols;
        std::array<std::span<const uint32_t>, 4> seqs;
        for (uint32_t c = 0; c < k; ++c) {
            const BNode* ch = node->child[c];
            if (ch->gstack.empty()) {  // nothing common below: it cannot contribute
                ++arena.mergesWithoutMatch;
                return;
            }
            for (const auto& iv : ch->gstack) symbols[c].push_back(iv.attr);
            seqs[c] = symbols[c];
        }
        detail::Matching m = detail::matchSequences(std::span(seqs.data(), k), mMatch);
        (m.exact ? arena.mergesExact : arena.mergesHeuristic)++;
        if (m.matches.empty()) {
            ++arena.mergesWithoutMatch;
            return;
        }
        arena.matched += m.matches.size() * k;
        arena.longestMatched = std::max<uint32_t>(arena.longestMatched, uint32_t(m.matches.size()));

        // Slots: matched terminals, and the gaps between them as wildcards, except that
        // a gap holding one and the same terminal in every child that has anything there
        // (a pinch-out: the layer is absent in the others) moves up as a terminal of zero
        // thickness where absent. Its heightfield is the one the wildcard would have had,
        // so this only removes intervals (and often whole children).
        std::vector<Slot> slots;
        std::array<uint32_t, 4> cursor{};
        const size_t nm = m.matches.size();
        for (size_t j = 0; j <= nm; ++j) {
            Slot gap;
            gap.wildcard = true;
            bool any = false, absorbable = mOptions.absorbPinchOuts;
            uint32_t attr = layout::kWildcard;
            for (uint32_t c = 0; c < k; ++c) {
                gap.from[c] = cursor[c];
                gap.to[c] = j < nm ? m.matches[j][c] : uint32_t(node->child[c]->gstack.size());
                const uint32_t len = gap.to[c] - gap.from[c];
                if (!len) continue;
                any = true;
                const uint32_t a = node->child[c]->gstack[gap.from[c]].attr;
                absorbable &= len == 1 && a != layout::kWildcard && (attr == layout::kWildcard || attr == a);
                attr = a;
            }
            if (any && absorbable) {
                Slot t;
                t.attr = attr;
                for (uint32_t c = 0; c < k; ++c) {
                    t.from[c] = gap.from[c];
                    t.pos[c] = gap.to[c] > gap.from[c] ? gap.from[c] : kAbsent;
                }
                slots.push_back(t);
                ++arena.absorbed;
            } else if (any) {
                slots.push_back(gap);
            }
            if (j < nm) {
                Slot t;
                t.attr = node->child[0]->gstack[m.matches[j][0]].attr;
                for (uint32_t c = 0; c < k; ++c) {
                    t.from[c] = gap.to[c];
                    t.pos[c] = m.matches[j][c];
                    cursor[c] = m.matches[j][c] + 1;
                }
                slots.push_back(t);
            }
        }

        const Rect& pr = node->rect;
        const uint32_t d = mSbr.dims().d;
        std::vector<std::pair<BuildHf*, BuildHf*>> aliases;  // (child hf, parent hf)
        // The top of child c's interval i as a packing source (nullptr hf: top d).
        auto topOf = [&](uint32_t c, uint32_t i) {
            Source src;
            src.hf = resolve(node->child[c]->gstack[i].hf);
            src.constant = d;
            return src;
        };
        for (const Slot& slot : slots) {
            std::array<Source, 4> src;
            bool allTopD = true;
            for (uint32_t c = 0; c < k; ++c) {
                // A wildcard ends at the top of the last interval of its gap; a terminal at
                // its own top, or where absent at the top of what lies below (0 if nothing).
                const uint32_t i = slot.wildcard ? slot.to[c] : slot.pos[c] != kAbsent ? slot.pos[c] + 1 : slot.from[c];
                if (i > 0) {
                    src[c] = topOf(c, i - 1);
                } else {
                    src[c].constant = 0;
                }
                allTopD &= !src[c].hf && src[c].constant == d;
            }
            BuildHf* top = nullptr;
            if (!allTopD) {
                top = arena.newHf(node);
                for (uint32_t c = 0; c < k; ++c) packQuadrant(top, pr, node->child[c]->rect, src[c]);
                // The child intervals whose tops are this one's now refer to it.
                for (uint32_t c = 0; c < k; ++c) {
                    if (slot.wildcard ? slot.to[c] > slot.from[c] : slot.pos[c] != kAbsent) {
                        const uint32_t i = slot.wildcard ? slot.to[c] - 1 : slot.pos[c];
                        aliases.emplace_back(node->child[c]->gstack[i].hf, top);
                    }
                }
            }
            node->gstack.push_back({slot.wildcard ? layout::kWildcard : slot.attr, top});
        }
        for (auto [from, to] : aliases) makeAlias(from, to);

        // Remove the moved intervals from the children: they become partial gstacks.
        bool childrenEmpty = true;
        for (uint32_t c = 0; c < k; ++c) {
            BNode* ch = node->child[c];
            std::vector<BInterval> kept;
            for (const Slot& slot : slots)
                if (slot.wildcard)
                    for (uint32_t i = slot.from[c]; i < slot.to[c]; ++i) kept.push_back(ch->gstack[i]);
            ch->gstack.swap(kept);
            childrenEmpty &= ch->gstack.empty() && ch->nChildren == 0;
        }
        if (childrenEmpty) node->nChildren = 0;  // everything moved up: node is a leaf
    }

    const Sbr& mSbr;
    const BuildOptions& mOptions;
    detail::MatchOptions mMatch;
    std::vector<uint32_t> mSeqOfColumn;
    std::vector<uint32_t> mSeqRep;  // sequence id -> a column having it
    std::vector<uint32_t> mPalette;
    std::vector<uint32_t> mLut;     // value -> palette index (u8/u16)
    std::vector<Result> mFrontierResults;
    size_t mFrontierCursor = 0;
};

// Palette: the distinct attribute values, ascending.
std::vector<uint32_t> buildPalette(const Sbr& sbr, unsigned threads) {
    const auto& attrs = sbr.attrArray();
    if (sbr.type() != AttrType::kU32) {
        std::vector<uint8_t> seen(size_t(attrMaxValue(sbr.type())) + 1, 0);
        for (uint32_t a : attrs) seen[a] = 1;
        std::vector<uint32_t> palette;
        for (uint32_t v = 0; v < seen.size(); ++v)
            if (seen[v]) palette.push_back(v);
        return palette;
    }
    const size_t chunks = std::max<size_t>(1, std::min<size_t>(64, attrs.size() / 65536));
    std::vector<std::vector<uint32_t>> parts(chunks);
    detail::parallelFor(chunks, threads, [&](uint64_t c) {
        const size_t b = attrs.size() * c / chunks, e = attrs.size() * (c + 1) / chunks;
        parts[c].assign(attrs.begin() + b, attrs.begin() + e);
        std::sort(parts[c].begin(), parts[c].end());
        parts[c].erase(std::unique(parts[c].begin(), parts[c].end()), parts[c].end());
    });
    std::vector<uint32_t> palette;
    for (auto& p : parts) {
        std::vector<uint32_t> merged;
        std::set_union(palette.begin(), palette.end(), p.begin(), p.end(), std::back_inserter(merged));
        palette.swap(merged);
    }
    return palette;
}

// Sequence ids: equal attribute sequences get equal ids (exact, hash-accelerated).
void buildSequenceIds(const Sbr& sbr, unsigned threads, std::vector<uint32_t>& seqOfColumn,
                      std::vector<uint32_t>& representative) {
    const uint64_t columns = sbr.dims().columns();
    std::vector<uint64_t> hashes(columns);
    const uint64_t blocks = (columns + 4095) / 4096;
    detail::parallelFor(blocks, threads, [&](uint64_t b) {
        const uint64_t c1 = std::min(columns, (b + 1) * 4096);
        for (uint64_t c = b * 4096; c < c1; ++c) {
            const auto a = sbr.attrs(c);
            hashes[c] = XXH3_64bits(a.data(), a.size() * sizeof(uint32_t));
        }
    });
    seqOfColumn.resize(columns);
    representative.clear();
    // Open addressing over (hash -> sequence id), grown at 50% load.
    struct Slot {
        uint64_t hash;
        uint32_t id;  // UINT32_MAX: empty
    };
    std::vector<Slot> table(1024, Slot{0, UINT32_MAX});
    uint64_t mask = table.size() - 1;
    auto equal = [&](uint64_t c, uint32_t id) {
        const auto a = sbr.attrs(c), b = sbr.attrs(representative[id]);
        return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
    };
    auto insertSlot = [&](std::vector<Slot>& t, uint64_t msk, Slot s) {
        for (uint64_t i = s.hash & msk;; i = (i + 1) & msk)
            if (t[i].id == UINT32_MAX) {
                t[i] = s;
                return;
            }
    };
    uint64_t last = UINT64_MAX;
    for (uint64_t c = 0; c < columns; ++c) {
        const uint64_t h = hashes[c];
        if (c > 0 && h == last && equal(c, seqOfColumn[c - 1])) {  // runs of equal columns
            seqOfColumn[c] = seqOfColumn[c - 1];
            continue;
        }
        last = h;
        uint64_t i = h & mask;
        for (;; i = (i + 1) & mask) {
            if (table[i].id == UINT32_MAX) break;
            if (table[i].hash == h && equal(c, table[i].id)) break;
        }
        if (table[i].id != UINT32_MAX) {
            seqOfColumn[c] = table[i].id;
            continue;
        }
        const uint32_t id = uint32_t(representative.size());
        representative.push_back(uint32_t(c));
        seqOfColumn[c] = id;
        table[i] = {h, id};
        if (representative.size() * 2 > table.size()) {
            std::vector<Slot> grown(table.size() * 2, Slot{0, UINT32_MAX});
            const uint64_t gmask = grown.size() - 1;
            for (const Slot& s : table)
                if (s.id != UINT32_MAX) insertSlot(grown, gmask, s);
            table.swap(grown);
            mask = gmask;
        }
    }
}

bool isConstant(const std::vector<uint32_t>& v) {
    return std::all_of(v.begin(), v.end(), [&](uint32_t x) { return x == v[0]; });
}

}  // namespace

Expected<QuadStack> buildQuadStack(const VolumeView& volume, const BuildOptions& options, BuildStats* stats) {
    if (!volume.data()) return Status(ErrorCode::kInvalidArgument, "volume has no data");
    resetPeakRss();
    const auto t0 = Clock::now();
    SbrOptions so;
    so.threads = options.threads;
    QS_ASSIGN_OR_RETURN(Sbr sbr, buildSbr(volume, so));
    const double sbrSeconds = secondsSince(t0);
    auto result = buildQuadStack(sbr, options, stats);
    if (result && stats) {
        stats->secondsSbr = sbrSeconds;
        stats->secondsTotal = secondsSince(t0);
        stats->peakMemoryBytes = peakRssBytes();
    }
    return result;
}

Expected<QuadStack> buildQuadStack(const Sbr& sbr, const BuildOptions& options, BuildStats* stats) {
    const auto t0 = Clock::now();
    const Dims dims = sbr.dims();
    QS_RETURN_IF_ERROR(checkDims(dims, sbr.type()));
    if (sbr.columnStarts().size() != dims.columns() + 1)
        return Status(ErrorCode::kInvalidArgument, "SBR is empty or inconsistent with its dimensions");
    BuildStats st;
    st.threads = detail::resolveThreads(options.threads);
    st.columns = dims.columns();
    st.voxels = dims.voxels();
    st.sbrRuns = sbr.totalRuns();
    st.maxRunsPerColumn = sbr.maxRuns();

    try {
        // Palette and sequence ids.
        auto tSeq = Clock::now();
        std::vector<uint32_t> palette = buildPalette(sbr, options.threads);
        if (palette.size() >= layout::kWildcard)
            return Status(ErrorCode::kLimitExceeded, "too many distinct attribute values");
        std::vector<uint32_t> seqOfColumn, representative;
        buildSequenceIds(sbr, options.threads, seqOfColumn, representative);
        st.distinctSequences = representative.size();
        st.paletteSize = palette.size();
        st.secondsSequences = secondsSince(tSeq);

        // Subdivision and merge.
        auto tTree = Clock::now();
        // Arenas own every build node and heightfield; pointers into them stay valid.
        std::vector<std::unique_ptr<Arena>> arenas;
        auto top = std::make_unique<Arena>();
        Builder builder(sbr, options, std::move(seqOfColumn), std::move(representative), palette);
        BNode* root = builder.run(*top, arenas);
        arenas.push_back(std::move(top));
        for (const auto& ap : arenas) {
            const Arena& a = *ap;
            st.mergesExact += a.mergesExact;
            st.mergesHeuristic += a.mergesHeuristic;
            st.mergesWithoutMatch += a.mergesWithoutMatch;
            st.matchedIntervals += a.matched;
            st.absorbedGaps += a.absorbed;
            st.longestMatchedSequence = std::max(st.longestMatchedSequence, a.longestMatched);
        }
        st.secondsTree = secondsSince(tTree);

        // Layout: breadth-first, children contiguous; heightfields in first-use order.
        auto tEnc = Clock::now();
        std::vector<const BNode*> order{root};
        std::vector<layout::Node> nodes;
        std::vector<layout::Interval> intervals;
        std::vector<BuildHf*> stored;
        std::vector<uint32_t> storedDepth;
        const uint32_t d = dims.d;
        auto inlineOrRecord = [&](BuildHf* h) -> uint32_t {
            if (h->emitted) return h->topWord;
            h->emitted = true;
            if (isConstant(h->data) && h->data[0] <= layout::kMaxInlineHeight) {
                h->topWord = layout::kInlineTop | h->data[0];
            } else {
                h->topWord = uint32_t(stored.size());
                stored.push_back(h);
                storedDepth.push_back(h->owner->depth);
            }
            return h->topWord;
        };
        // A top at d that cannot be inlined (d >= 2^31) is one shared constant record.
        int64_t topDRecord = -1;
        for (size_t i = 0; i < order.size(); ++i) {
            const BNode* n = order[i];
            layout::Node rec{0, uint32_t(intervals.size())};
            if (n->nChildren) {
                rec.firstChild = uint32_t(order.size());
                for (uint32_t c = 0; c < n->nChildren; ++c) order.push_back(n->child[c]);
            } else {
                ++st.leaves;
            }
            if (n->gstack.empty()) ++st.emptyNodes;
            st.depth = std::max(st.depth, n->depth);
            nodes.push_back(rec);
            for (const BInterval& iv : n->gstack) {
                uint32_t topWord;
                BuildHf* h = resolve(iv.hf);
                if (!h) {
                    if (d <= layout::kMaxInlineHeight) {
                        topWord = layout::kInlineTop | d;
                    } else {
                        if (topDRecord < 0) {
                            topDRecord = int64_t(stored.size());
                            stored.push_back(nullptr);
                            storedDepth.push_back(0);
                        }
                        topWord = uint32_t(topDRecord);
                    }
                } else {
                    topWord = inlineOrRecord(h);
                }
                intervals.push_back({iv.attr, topWord});
                if (topWord & layout::kInlineTop) ++st.inlineTops;
                (iv.attr == layout::kWildcard ? st.wildcardIntervals : st.terminalIntervals)++;
            }
            if (order.size() > layout::kWildcard || intervals.size() > layout::kWildcard)
                return Status(ErrorCode::kLimitExceeded, "QuadStack exceeds 2^32 nodes or intervals");
        }
        nodes.push_back({0, uint32_t(intervals.size())});  // sentinel

        // Encode the stored heightfields in parallel, then concatenate.
        std::vector<layout::HeightfieldRecord> records(stored.size() + 1);
        std::vector<std::vector<uint8_t>> payloads(stored.size());
        std::vector<Status> errors(stored.size());
        detail::parallelFor(stored.size(), options.threads, [&](uint64_t i) {
            layout::HeightfieldRecord& r = records[i];
            if (!stored[i]) {
                r = {uint8_t(layout::HfCodec::kConstant), 0, 0, 0, d, 0};
                return;
            }
            const Rect& rr = stored[i]->owner->rect;
            errors[i] = encodeHeightfield(stored[i]->data, rr.w, rr.h, options.heightfields, r, payloads[i]);
            r.depth = uint8_t(storedDepth[i]);
            r.flags = 0;
        });
        for (const Status& e : errors) QS_RETURN_IF_ERROR(e);
        std::vector<uint8_t> data;
        uint64_t total = 0;
        for (const auto& p : payloads) total += p.size();
        data.reserve(total);
        const uint64_t rawBytesPerSample = d <= 0xFFFF ? 2 : 4;
        for (size_t i = 0; i < stored.size(); ++i) {
            records[i].offset = data.size();
            data.insert(data.end(), payloads[i].begin(), payloads[i].end());
            if (stored[i]) {
                st.heightfieldSamples += stored[i]->owner->rect.area();
                st.rawHeightfieldBytes += stored[i]->owner->rect.area() * rawBytesPerSample;
            }
        }
        records.back() = {0, 0, 0, 0, 0, data.size()};
        st.secondsEncode = secondsSince(tEnc);

        st.nodes = nodes.size() - 1;
        st.intervals = intervals.size();
        st.heightfields = stored.size();
        st.treeBytes = nodes.size() * sizeof(layout::Node);
        st.gstackBytes = intervals.size() * sizeof(layout::Interval);
        st.heightfieldDirBytes = records.size() * sizeof(layout::HeightfieldRecord);
        st.heightfieldDataBytes = data.size();
        st.paletteBytes = palette.size() * sizeof(uint32_t);
        st.totalBytes = st.treeBytes + st.gstackBytes + st.heightfieldDirBytes + st.heightfieldDataBytes +
                        st.paletteBytes;
        // Free the build structures before assembling (lower peak memory).
        arenas.clear();
        QuadStack result = QuadStack::fromArrays(sbr.desc(), std::move(nodes), std::move(intervals),
                                                 std::move(records), std::move(data), std::move(palette));
        st.secondsTotal = secondsSince(t0);
        st.peakMemoryBytes = peakRssBytes();
        if (stats) *stats = st;
        return result;
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory while building the QuadStack");
    }
}

}  // namespace qs
