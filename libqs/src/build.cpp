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
#include <bit>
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
    uint32_t run = kNoRun;        // the child (a leaf)'s SBR run, or
    uint32_t constant = 0;        // a constant
};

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
    // Largest node (columns) for which a collapse into one leaf is considered.
    static constexpr uint64_t kCollapseMaxArea = 1024;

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

    // Copies a child's quadrant of values into a parent's samples (parent.w × parent.h).
    void packQuadrant(uint32_t* dst, const Rect& parent, const Rect& child, const Source& src) const {
        for (uint32_t y = 0; y < child.h; ++y) {
            uint32_t* out = dst + size_t(child.y0 - parent.y0 + y) * parent.w + (child.x0 - parent.x0);
            if (src.hf) {
                std::memcpy(out, src.hf->data.data() + size_t(y) * child.w, child.w * sizeof(uint32_t));
            } else if (src.run != kNoRun) {
                for (uint32_t x = 0; x < child.w; ++x)
                    out[x] = mSbr.tops(mSbr.columnIndex(child.x0 + x, child.y0 + y))[src.run];
            } else {
                std::fill(out, out + child.w, src.constant);
            }
        }
    }

public:
    // The tops of SBR run `run` over a leaf's rectangle.
    std::vector<uint32_t> leafTops(const Rect& r, uint32_t run) const {
        std::vector<uint32_t> v(size_t(r.area()));
        for (uint32_t y = 0; y < r.h; ++y)
            for (uint32_t x = 0; x < r.w; ++x)
                v[size_t(y) * r.w + x] = mSbr.tops(mSbr.columnIndex(r.x0 + x, r.y0 + y))[run];
        return v;
    }

private:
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
            leaf->gstack[k].run = k + 1 < m ? k : kNoRun;  // the last run ends at d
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
        bool absorbed = false;           // a pinch-out gap moved up as a terminal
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
        std::vector<Slot> slots = planSlots(node, m);
        if (collapseIfCheaper(node, std::span(seqs.data(), k), slots, arena)) return;
        if (m.matches.empty()) {
            ++arena.mergesWithoutMatch;
            return;
        }
        arena.matched += m.matches.size() * k;
        arena.longestMatched = std::max<uint32_t>(arena.longestMatched, uint32_t(m.matches.size()));
        applySlots(node, slots, arena);
    }

    // Slots: matched terminals, and the gaps between them as wildcards, except that a gap
    // holding one and the same terminal in every child that has anything there (a
    // pinch-out: the layer is absent in the others) moves up as a terminal of zero
    // thickness where absent. Its heightfield is the one the wildcard would have had, so
    // this only removes intervals (and often whole children).
    std::vector<Slot> planSlots(const BNode* node, const detail::Matching& m) const {
        const uint32_t k = node->nChildren;
        std::vector<Slot> slots;
        if (m.matches.empty()) return slots;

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
                t.absorbed = true;
                slots.push_back(t);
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
        return slots;
    }

    // The top of child c's interval i as a packing source.
    Source topOf(const BNode* node, uint32_t c, uint32_t i) const {
        const BInterval& iv = node->child[c]->gstack[i];
        Source src;
        src.hf = resolve(iv.hf);
        src.run = src.hf ? kNoRun : iv.run;
        src.constant = mSbr.dims().d;
        return src;
    }

    // Source of a slot's top in child c: a wildcard ends at the top of the last interval
    // of its gap; a terminal at its own top, or where absent at the top of what lies
    // below it (0 when nothing does).
    Source slotSource(const BNode* node, const Slot& slot, uint32_t c) const {
        const uint32_t i = slot.wildcard ? slot.to[c] : slot.pos[c] != kAbsent ? slot.pos[c] + 1 : slot.from[c];
        if (i > 0) return topOf(node, c, i - 1);
        Source zero;
        zero.constant = 0;
        return zero;
    }

    static bool isTopD(const Source& s, uint32_t d) { return !s.hf && s.run == kNoRun && s.constant == d; }

    // Estimated stored bytes of a heightfield with these samples: 0 when constant (an
    // inline top), else its directory record plus the smaller of raw and a block-codec
    // estimate (per 4×4 block, the bits of its range).
    static uint64_t estimateHfBytes(const uint32_t* v, const Rect& r) {
        const uint64_t n = r.area();
        const auto [mn, mx] = std::minmax_element(v, v + n);
        if (*mn == *mx && *mn <= layout::kMaxInlineHeight) return 0;
        const uint64_t raw = uint64_t(*mx) - *mn <= 0xFFFF ? (2 * n + 3) / 4 * 4 : 4 * n;
        uint64_t block = 20;
        for (uint32_t by = 0; by < r.h; by += 4)
            for (uint32_t bx = 0; bx < r.w; bx += 4) {
                uint32_t lo = UINT32_MAX, hi = 0, cells = 0;
                for (uint32_t y = by; y < std::min(r.h, by + 4); ++y)
                    for (uint32_t x = bx; x < std::min(r.w, bx + 4); ++x, ++cells) {
                        lo = std::min(lo, v[size_t(y) * r.w + x]);
                        hi = std::max(hi, v[size_t(y) * r.w + x]);
                    }
                block += (uint64_t(cells) * std::bit_width(hi - lo) + 7) / 8 + 3;
            }
        return sizeof(layout::HeightfieldRecord) + std::min(raw, block);
    }

    // Estimated bytes of child c's interval i's top when it stays in the child.
    uint64_t childTopBytes(const BNode* node, uint32_t c, uint32_t i, std::vector<uint32_t>& scratch) const {
        const BNode* ch = node->child[c];
        const Source src = topOf(node, c, i);
        if (isTopD(src, mSbr.dims().d)) return 0;
        scratch.resize(size_t(ch->rect.area()));
        packQuadrant(scratch.data(), ch->rect, ch->rect, src);
        return estimateHfBytes(scratch.data(), ch->rect);
    }

    // When every child is a leaf, a single leaf holding a common supersequence of their
    // attribute sequences (each symbol of zero thickness where a child lacks it) is an
    // alternative to the merge's partial gstacks: it removes the children and their
    // intervals at the cost of heightfields over the whole node. The cheaper of the two,
    // by the estimates above, is kept.
    bool collapseIfCheaper(BNode* node, std::span<const std::span<const uint32_t>> seqs,
                           const std::vector<Slot>& slots, Arena& arena) {
        const uint32_t k = node->nChildren;
        const Rect& pr = node->rect;
        if (!mOptions.collapseLeaves || pr.area() > kCollapseMaxArea) return false;
        size_t longest = 0;
        for (uint32_t c = 0; c < k; ++c) {
            const BNode* ch = node->child[c];
            if (ch->nChildren) return false;
            for (const BInterval& iv : ch->gstack)
                if (iv.attr == layout::kWildcard) return false;
            longest = std::max(longest, ch->gstack.size());
        }
        const detail::Supersequence sup = detail::supersequence(seqs);
        const size_t r = sup.symbols.size();
        if (r > 2 * longest + 8) return false;
        const uint32_t d = mSbr.dims().d;
        std::vector<uint32_t> scratch(size_t(pr.area())), childScratch;

        // Cost of the merge as planned (slots), parent and children.
        uint64_t mergeCost = 0;
        bool childrenRemain = slots.empty();
        for (const Slot& slot : slots) {
            mergeCost += sizeof(layout::Interval);
            bool allTopD = true;
            for (uint32_t c = 0; c < k; ++c) {
                const Source src = slotSource(node, slot, c);
                allTopD &= isTopD(src, d);
                packQuadrant(scratch.data(), pr, node->child[c]->rect, src);
            }
            if (!allTopD) mergeCost += estimateHfBytes(scratch.data(), pr);
            if (slot.wildcard)
                for (uint32_t c = 0; c < k; ++c)
                    for (uint32_t i = slot.from[c]; i < slot.to[c]; ++i) {
                        childrenRemain = true;
                        mergeCost += sizeof(layout::Interval);
                        if (i + 1 < slot.to[c]) mergeCost += childTopBytes(node, c, i, childScratch);
                    }
        }
        if (slots.empty())
            for (uint32_t c = 0; c < k; ++c)
                for (uint32_t i = 0; i < node->child[c]->gstack.size(); ++i)
                    mergeCost += sizeof(layout::Interval) + childTopBytes(node, c, i, childScratch);
        if (childrenRemain) mergeCost += k * sizeof(layout::Node);

        // Cost of the collapsed leaf. For symbol j and child c: the child's interval
        // there, or the last one below it (zero thickness), or the bottom.
        std::vector<std::array<Source, 4>> sources(r);
        std::vector<uint8_t> topD(r, 1);
        uint64_t collapseCost = r * sizeof(layout::Interval);
        for (uint32_t c = 0; c < k; ++c) {
            const auto& map = sup.map[c];
            size_t i = 0;
            for (size_t j = 0; j < r; ++j) {
                while (i < map.size() && map[i] <= j) ++i;  // intervals at or below j
                Source src;
                if (i > 0) {
                    src = topOf(node, c, uint32_t(i - 1));
                } else {
                    src.constant = 0;
                }
                sources[j][c] = src;
                topD[j] &= isTopD(src, d) ? 1 : 0;
            }
        }
        for (size_t j = 0; j < r && collapseCost < mergeCost; ++j) {
            if (topD[j]) continue;
            for (uint32_t c = 0; c < k; ++c) packQuadrant(scratch.data(), pr, node->child[c]->rect, sources[j][c]);
            collapseCost += estimateHfBytes(scratch.data(), pr);
        }
        if (collapseCost >= mergeCost) return false;

        std::vector<BInterval> gstack(r);
        for (size_t j = 0; j < r; ++j) {
            gstack[j].attr = sup.symbols[j];
            if (topD[j]) continue;
            BuildHf* top = arena.newHf(node);
            for (uint32_t c = 0; c < k; ++c) packQuadrant(top->data.data(), pr, node->child[c]->rect, sources[j][c]);
            gstack[j].hf = top;
        }
        for (uint32_t c = 0; c < k; ++c)
            for (BInterval& iv : node->child[c]->gstack)
                if (iv.hf) std::vector<uint32_t>().swap(iv.hf->data);  // nothing else refers to it
        node->gstack = std::move(gstack);
        node->nChildren = 0;
        ++arena.collapsed;
        return true;
    }

    void applySlots(BNode* node, const std::vector<Slot>& slots, Arena& arena) {
        const uint32_t k = node->nChildren;
        const Rect& pr = node->rect;
        for (const Slot& slot : slots) arena.absorbed += slot.absorbed ? 1 : 0;
        const uint32_t d = mSbr.dims().d;
        std::vector<std::pair<BuildHf*, BuildHf*>> aliases;  // (child hf, parent hf)
        std::vector<std::pair<BInterval*, BuildHf*>> retarget;  // leaf intervals -> parent hf
        for (const Slot& slot : slots) {
            std::array<Source, 4> src;
            bool allTopD = true;
            for (uint32_t c = 0; c < k; ++c) {
                src[c] = slotSource(node, slot, c);
                allTopD &= isTopD(src[c], d);
            }
            BuildHf* top = nullptr;
            if (!allTopD) {
                top = arena.newHf(node);
                for (uint32_t c = 0; c < k; ++c) packQuadrant(top->data.data(), pr, node->child[c]->rect, src[c]);
                // The child intervals whose tops are this one's now refer to it.
                for (uint32_t c = 0; c < k; ++c) {
                    if (slot.wildcard ? slot.to[c] > slot.from[c] : slot.pos[c] != kAbsent) {
                        const uint32_t i = slot.wildcard ? slot.to[c] - 1 : slot.pos[c];
                        BInterval& iv = node->child[c]->gstack[i];
                        if (iv.hf)
                            aliases.emplace_back(iv.hf, top);
                        else
                            retarget.emplace_back(&iv, top);
                    }
                }
            }
            node->gstack.push_back({slot.wildcard ? layout::kWildcard : slot.attr, kNoRun, top});
        }
        for (auto [from, to] : aliases) makeAlias(from, to);
        for (auto [iv, to] : retarget) {
            iv->hf = to;
            iv->run = kNoRun;
        }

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
    if (options.lossy.active()) {
        // Lossy: transform the SBR (qs/lossy.h), then build it exactly; heights then lie
        // on the quantiser's grid, which the block codec exploits.
        const auto tLossy = Clock::now();
        LossyReport report;
        QS_ASSIGN_OR_RETURN(Sbr transformed, applyLossy(sbr, options.lossy, &report, options.threads));
        BuildOptions exact = options;
        exact.lossy = {};
        if (options.lossy.maxError) {
            exact.heightfields.quantStep = uint32_t(std::min<uint64_t>(2 * uint64_t(options.lossy.maxError) + 1, UINT32_MAX));
            exact.heightfields.quantTop = sbr.dims().d;
        }
        const double secondsLossy = secondsSince(tLossy);
        auto result = buildQuadStack(transformed, exact, stats);
        if (result && stats) {
            stats->lossy = report;
            stats->secondsLossy = secondsLossy;
            stats->secondsTotal += secondsLossy;
        }
        return result;
    }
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
            st.collapsedNodes += a.collapsed;
            st.longestMatchedSequence = std::max(st.longestMatchedSequence, a.longestMatched);
        }
        st.secondsTree = secondsSince(tTree);

        // Layout: breadth-first, children contiguous; heightfields in first-use order.
        auto tEnc = Clock::now();
        std::vector<const BNode*> order{root};
        std::vector<layout::Node> nodes;
        std::vector<layout::Interval> intervals;
        // A stored heightfield: a built one, or a leaf's own tops copied from the SBR.
        struct Stored {
            const std::vector<uint32_t>* data = nullptr;  // nullptr: the shared top-d record
            std::vector<uint32_t> own;
            Rect rect{};
            uint32_t depth = 0;
        };
        std::vector<Stored> stored;
        const uint32_t d = dims.d;
        auto inlineOrStore = [&](std::vector<uint32_t>* values, std::vector<uint32_t> own, const BNode* owner) {
            const std::vector<uint32_t>& v = values ? *values : own;
            if (isConstant(v) && v[0] <= layout::kMaxInlineHeight) return layout::kInlineTop | v[0];
            Stored e;
            e.rect = owner->rect;
            e.depth = owner->depth;
            e.own = std::move(own);
            e.data = values;
            stored.push_back(std::move(e));
            return uint32_t(stored.size() - 1);
        };
        auto inlineOrRecord = [&](BuildHf* h) -> uint32_t {
            if (h->emitted) return h->topWord;
            h->emitted = true;
            h->topWord = inlineOrStore(&h->data, {}, h->owner);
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
                if (!h && iv.run != kNoRun) {
                    topWord = inlineOrStore(nullptr, builder.leafTops(n->rect, iv.run), n);
                } else if (!h) {
                    if (d <= layout::kMaxInlineHeight) {
                        topWord = layout::kInlineTop | d;
                    } else {
                        if (topDRecord < 0) {
                            topDRecord = int64_t(stored.size());
                            stored.emplace_back();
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
            const Stored& e = stored[i];
            if (!e.data && e.own.empty()) {
                r = {uint8_t(layout::HfCodec::kConstant), 0, 0, 0, d, 0};
                return;
            }
            errors[i] = encodeHeightfield(e.data ? *e.data : e.own, e.rect.w, e.rect.h, options.heightfields, r,
                                          payloads[i]);
            r.depth = uint8_t(e.depth);
            r.flags = 0;
            std::vector<uint32_t>().swap(stored[i].own);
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
            ++st.codecCount[std::min<uint32_t>(records[i].codec, 4)];
            if (records[i].codec == uint8_t(layout::HfCodec::kBlock)) ++st.blockSizeCount[records[i].param];
            if (stored[i].rect.w) {
                st.heightfieldSamples += stored[i].rect.area();
                st.rawHeightfieldBytes += stored[i].rect.area() * rawBytesPerSample;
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
