// QuadStack construction, step 3 (paper §5.3 and §5.5): one post-order traversal of the
// implicit quadtree does the top-down subdivision and the bottom-up merge at once: a
// rectangle whose columns all share a sequence id is uniform and becomes (part of) a
// leaf; at the first non-uniform rectangle the uniform children are materialised as
// leaves (gstacks straight from the SBR) and the children's gstacks are merged: the
// optimal common subsequence of terminal attributes moves up (matching.cpp), gaps become
// wildcards, and the children keep only what was not moved (partial gstacks, §5.5). The
// moved intervals' heightfields are the packing of the children's quadrants (§5.2); the
// children's heightfields they equal become aliases of them.
#include <algorithm>
#include <bit>
#include <cstring>

#include "internal.h"
#include "qs/detail/matching.h"
#include "qs/detail/parallel.h"

namespace qs::build_detail {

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

namespace {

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

}  // namespace

BNode* buildTree(const Sbr& sbr, const BuildOptions& options, std::vector<uint32_t> seqOfColumn,
                 std::vector<uint32_t> representative, std::vector<uint32_t> palette, Arena& top,
                 std::vector<std::unique_ptr<Arena>>& arenas) {
    Builder builder(sbr, options, std::move(seqOfColumn), std::move(representative), std::move(palette));
    return builder.run(top, arenas);
}

}  // namespace qs::build_detail
