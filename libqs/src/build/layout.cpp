// QuadStack construction, step 4: the build-time tree as the file's arrays. Nodes are
// laid out breadth-first with contiguous children. Every interval's top refers to exactly
// one stored heightfield: the top of the last child interval under a wildcard equals that
// wildcard's top, so it refers to the parent's heightfield (owned by the ancestor,
// addressed by its depth) instead of storing a copy. Constant tops are stored inline in
// the interval. Heightfields are stored in first-reference order, so the output does not
// depend on the thread count.
#include <algorithm>

#include "internal.h"

namespace qs::build_detail {

namespace {

bool isConstant(std::span<const uint32_t> v) {
    return std::all_of(v.begin(), v.end(), [&](uint32_t x) { return x == v[0]; });
}

// Whether the tops of SBR run `run` over a leaf's rectangle are all the same (in *value).
bool leafTopsConstant(const Sbr& sbr, const Rect& r, uint32_t run, uint32_t* value) {
    *value = sbr.tops(sbr.columnIndex(r.x0, r.y0))[run];
    for (uint32_t y = 0; y < r.h; ++y)
        for (uint32_t x = 0; x < r.w; ++x)
            if (sbr.tops(sbr.columnIndex(r.x0 + x, r.y0 + y))[run] != *value) return false;
    return true;
}

}  // namespace

std::span<const uint32_t> StoredHf::samples(const Sbr& sbr, std::vector<uint32_t>& buffer) const {
    if (data) return *data;
    if (run == kNoRun) return {};
    buffer.resize(size_t(rect.area()));
    for (uint32_t y = 0; y < rect.h; ++y)
        for (uint32_t x = 0; x < rect.w; ++x)
            buffer[size_t(y) * rect.w + x] = sbr.tops(sbr.columnIndex(rect.x0 + x, rect.y0 + y))[run];
    return buffer;
}

Status layoutTree(const Sbr& sbr, BNode* root, TreeLayout& out, BuildStats& st) {
    std::vector<BNode*> order{root};
    std::vector<layout::Node>& nodes = out.nodes;
    std::vector<layout::Interval>& intervals = out.intervals;
    std::vector<StoredHf>& stored = out.stored;
    const uint32_t d = sbr.dims().d;
    // values: a built heightfield's samples; else the tops of SBR run `run` of the owner (a leaf).
    auto inlineOrStore = [&](const std::vector<uint32_t>* values, uint32_t run, const BNode* owner) {
        uint32_t v0 = 0;
        const bool constant = values ? (v0 = (*values)[0], isConstant(*values)) : leafTopsConstant(sbr, owner->rect, run, &v0);
        if (constant && v0 <= layout::kMaxInlineHeight) return layout::kInlineTop | v0;
        StoredHf e;
        e.rect = owner->rect;
        e.depth = owner->depth;
        e.data = values;
        e.run = values ? kNoRun : run;
        stored.push_back(e);
        return uint32_t(stored.size() - 1);
    };
    auto inlineOrRecord = [&](BuildHf* h) -> uint32_t {
        if (h->emitted) return h->topWord;
        h->emitted = true;
        h->topWord = inlineOrStore(&h->data, kNoRun, h->owner);
        return h->topWord;
    };
    // A top at d that cannot be inlined (d >= 2^31) is one shared constant record.
    int64_t topDRecord = -1;
    for (size_t i = 0; i < order.size(); ++i) {
        BNode* n = order[i];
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
                topWord = inlineOrStore(nullptr, iv.run, n);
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
        std::vector<BInterval>().swap(n->gstack);  // laid out: not needed again (lower peak memory)
        if (order.size() > layout::kWildcard || intervals.size() > layout::kWildcard)
            return Status(ErrorCode::kLimitExceeded, "QuadStack exceeds 2^32 nodes or intervals");
    }
    nodes.push_back({0, uint32_t(intervals.size())});  // sentinel
    return Status::ok();
}

}  // namespace qs::build_detail
