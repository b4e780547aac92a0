// Layer surfaces straight from the tree (docs/ARCHITECTURE.md §5; the structure is format-spec §5–§7,
// the column semantics those of QuadStack::column in query.cpp).
//
// A column's runs are defined recursively: the root covers z in [0, d); within a range
// [lo, hi) handed to a node, the node's interval i covers [max(lo, top(i-1)), min(hi,
// top(i))) (its first interval starts at lo, the bottom of the parent's wildcard), a
// terminal gives a run, a wildcard hands its part to the child holding the column. The
// ranges a node receives are those of its parent's wildcards, in order. This file
// evaluates that definition node by node instead of column by column: a node receives,
// for every column of its rectangle, the ranges of its parent's wildcards; it evaluates
// its interval tops over its rectangle (one pass over each heightfield), records the
// runs of the unit and writes the ranges of its own wildcards for each child quadrant,
// then recurses into that child. Work per node is area × (intervals + ranges); no voxel
// is visited.
//
// The runs found this way arrive node by node, not bottom-up per column, so they are
// collected, bucketed by column (counting sort) and merged per column: adjacent runs of
// the unit (e.g. across a zero-thickness interval of another unit) are one run, as in
// QuadStack::column.
#include "qs/surface.h"

#include <algorithm>
#include <limits>
#include <string>

#include "qs/codec.h"
#include "qs/geo.h"

namespace qs {

using layout::Rect;

uint64_t UnitExtent::presentColumns() const {
    return uint64_t(std::count_if(runs.begin(), runs.end(), [](uint32_t r) { return r != 0; }));
}

namespace {

struct Occ {
    uint64_t column;
    uint32_t bottom, top;
};

class SurfaceWalker {
public:
    SurfaceWalker(const QuadStack& q, uint32_t paletteIndex)
        : mQ(q), mS(q.sections()), mAttr(paletteIndex) {}

    Status run() {
        const Dims& d = mQ.dims();
        mPath[0] = {0, 0, d.w, d.h};
        std::vector<uint32_t> root(size_t(d.columns()) * 2);
        for (size_t c = 0; c < root.size(); c += 2) root[c + 1] = d.d;
        return visit(0, 0, root, 1);
    }

    std::vector<Occ>& occurrences() { return mOcc; }

private:
    // Ranges: for every column of path[depth] (row-major), `groups` pairs (lo, hi).
    Status visit(uint32_t node, uint32_t depth, const std::vector<uint32_t>& ranges, uint32_t groups) {
        if (uint64_t(node) + 1 >= mS.nodes.size())
            return {ErrorCode::kCorrupt, "node " + std::to_string(node) + " is out of range"};
        const Rect r = mPath[depth];
        const uint32_t b = mS.nodes[node].firstInterval, e = mS.nodes[node + 1].firstInterval;
        const uint32_t child = mS.nodes[node].firstChild;
        const bool canDescend = child != 0 && depth + 1 < layout::kMaxDepth;
        if (b == e) {  // no gstack here: the child resolves the same ranges
            if (!canDescend) return Status::ok();
            for (uint32_t ci = 0, n = layout::childCount(r); ci < n; ++ci) {
                const Rect cr = layout::childRect(r, ci);
                std::vector<uint32_t> sub(size_t(cr.area()) * groups * 2);
                for (uint32_t y = 0; y < cr.h; ++y) {
                    const uint32_t* src = &ranges[(size_t(cr.y0 - r.y0 + y) * r.w + (cr.x0 - r.x0)) * groups * 2];
                    std::copy(src, src + size_t(cr.w) * groups * 2, &sub[size_t(y) * cr.w * groups * 2]);
                }
                mPath[depth + 1] = cr;
                QS_RETURN_IF_ERROR(visit(child + ci, depth + 1, sub, groups));
            }
            return Status::ok();
        }
        // Wildcard ordinals of this node's intervals.
        std::vector<uint32_t> ordinal(e - b, UINT32_MAX);
        uint32_t wildcards = 0;
        for (uint32_t i = b; i < e; ++i)
            if (mS.intervals[i].attr == layout::kWildcard) ordinal[i - b] = wildcards++;
        if (!canDescend || wildcards == 0) {
            process(r, b, e, ranges, groups, depth, ordinal, nullptr, 0);
            return Status::ok();
        }
        for (uint32_t ci = 0, n = layout::childCount(r); ci < n; ++ci) {
            const Rect cr = layout::childRect(r, ci);
            std::vector<uint32_t> out(size_t(cr.area()) * wildcards * 2, 0);
            process(cr, b, e, ranges, groups, depth, ordinal, out.data(), wildcards);
            mPath[depth + 1] = cr;
            QS_RETURN_IF_ERROR(visit(child + ci, depth + 1, out, wildcards));
        }
        return Status::ok();
    }

    // Evaluates intervals [b, e) of the node at `depth` over the sub-rectangle `area` of
    // its rectangle: records the unit's runs and, when `out` is given, writes the range
    // of every wildcard (by ordinal) for each column of `area` (zero where not visited).
    void process(const Rect& area, uint32_t b, uint32_t e, const std::vector<uint32_t>& ranges, uint32_t groups,
                 uint32_t depth, const std::vector<uint32_t>& ordinal, uint32_t* out, uint32_t wildcards) {
        const Rect& r = mPath[depth];
        const uint32_t m = e - b;
        const size_t n = size_t(area.area());
        // tops[k * n + c]: top of interval b + k at column c of `area`, one heightfield pass each.
        mTops.resize(size_t(m) * n);
        for (uint32_t k = 0; k < m; ++k) {
            uint32_t* t = &mTops[size_t(k) * n];
            const uint32_t top = mS.intervals[b + k].top;
            if (top & layout::kInlineTop) {
                std::fill(t, t + n, top & layout::kMaxInlineHeight);
                continue;
            }
            const layout::HeightfieldRecord& rec = mS.heightfields[top];
            const Rect& dom = mPath[rec.depth];
            const uint8_t* payload = mS.heightfieldData.data() + rec.offset;
            for (uint32_t y = 0; y < area.h; ++y)
                for (uint32_t x = 0; x < area.w; ++x)
                    *t++ = heightfieldSample(rec, payload, dom.w, area.x0 + x - dom.x0, area.y0 + y - dom.y0);
        }
        const uint64_t volumeWidth = mQ.dims().w;
        for (uint32_t y = 0; y < area.h; ++y)
            for (uint32_t x = 0; x < area.w; ++x) {
                const size_t c = size_t(y) * area.w + x;
                const uint32_t gx = area.x0 + x, gy = area.y0 + y;
                const uint32_t* rg = &ranges[(size_t(gy - r.y0) * r.w + (gx - r.x0)) * groups * 2];
                uint32_t* o = out ? out + c * wildcards * 2 : nullptr;
                const uint64_t column = uint64_t(gy) * volumeWidth + gx;
                uint32_t k = 0;
                for (uint32_t g = 0; g < groups; ++g) {
                    const uint32_t lo = rg[2 * g], hi = rg[2 * g + 1];
                    if (hi <= lo) continue;
                    while (k < m && mTops[size_t(k) * n + c] <= lo) ++k;
                    uint32_t bottom = lo;
                    while (k < m && bottom < hi) {
                        const uint32_t t = mTops[size_t(k) * n + c];
                        const uint32_t top = std::min(t, hi);
                        if (top > bottom) {
                            const uint32_t attr = mS.intervals[b + k].attr;
                            if (attr == mAttr) {
                                mOcc.push_back({column, bottom, top});
                            } else if (layout::isBrickAttr(attr)) {  // the unit's voxels of a brick (format 1.1)
                                mRuns.clear();
                                mQ.appendBrickRuns(attr, r, gx, gy, bottom, top, mRuns);
                                for (const ColumnRun& run : mRuns)
                                    if (run.value == mS.palette[mAttr]) mOcc.push_back({column, run.bottom, run.top});
                            }
                            else if (attr == layout::kWildcard && o)
                                o[2 * ordinal[k]] = bottom, o[2 * ordinal[k] + 1] = top;
                            bottom = top;
                        }
                        if (t > hi) break;  // continues above this range (only in a damaged file)
                        ++k;
                    }
                }
            }
    }

    const QuadStack& mQ;
    const QuadStackSections& mS;
    uint32_t mAttr;
    Rect mPath[layout::kMaxDepth];
    std::vector<uint32_t> mTops;
    std::vector<Occ> mOcc;
    std::vector<ColumnRun> mRuns;  // a brick piece's runs
};

}  // namespace

Expected<UnitExtent> unitExtent(const QuadStack& q, uint32_t value, Occurrence occurrence) {
    const Dims& d = q.dims();
    UnitExtent ext;
    ext.width = d.w;
    ext.height = d.h;
    const uint64_t columns = d.columns();
    ext.bottom.assign(columns, 0);
    ext.top.assign(columns, 0);
    ext.runs.assign(columns, 0);
    const auto& palette = q.sections().palette;
    const auto it = std::find(palette.begin(), palette.end(), value);
    if (it == palette.end() || q.nodeCount() == 0) return ext;
    SurfaceWalker walker(q, uint32_t(it - palette.begin()));
    QS_RETURN_IF_ERROR(walker.run());
    std::vector<Occ>& occ = walker.occurrences();
    // Bucket by column (counting sort), then merge each column's runs bottom-up.
    std::vector<uint64_t> start(columns + 1, 0);
    for (const Occ& o : occ) ++start[o.column + 1];
    for (uint64_t c = 0; c < columns; ++c) start[c + 1] += start[c];
    std::vector<std::pair<uint32_t, uint32_t>> sorted(occ.size());
    {
        std::vector<uint64_t> fill(start.begin(), start.end() - 1);
        for (const Occ& o : occ) sorted[fill[o.column]++] = {o.bottom, o.top};
    }
    occ.clear();
    occ.shrink_to_fit();
    for (uint64_t c = 0; c < columns; ++c) {
        auto* first = sorted.data() + start[c];
        auto* last = sorted.data() + start[c + 1];
        if (first == last) continue;
        std::sort(first, last);
        // Merge adjacent runs in place.
        auto* w = first;
        for (auto* p = first + 1; p < last; ++p) {
            if (p->first == w->second)
                w->second = p->second;
            else
                *++w = *p;
        }
        const auto* lowest = first;
        const auto* highest = w;
        ext.runs[c] = uint32_t(w - first + 1);
        switch (occurrence) {
            case Occurrence::kEnvelope: ext.bottom[c] = lowest->first, ext.top[c] = highest->second; break;
            case Occurrence::kUppermost: ext.bottom[c] = highest->first, ext.top[c] = highest->second; break;
            case Occurrence::kLowermost: ext.bottom[c] = lowest->first, ext.top[c] = lowest->second; break;
        }
    }
    return ext;
}

Expected<std::array<double, 6>> columnGeotransform(const Georeference& g) {
    const auto& m = g.voxelToCrs;
    if (m[2] != 0.0 || m[6] != 0.0)
        return Status(ErrorCode::kUnsupported,
                      "the georeference tilts the vertical axis (the CRS X/Y of a column change with the voxel "
                      "height), so a surface is not a grid in the CRS");
    return std::array<double, 6>{m[3], m[0], m[1], m[7], m[4], m[5]};
}

Expected<SurfaceGrid> surfaceGrid(const UnitExtent& extent, SurfaceSide side, const Georeference* georef) {
    if (georef) QS_RETURN_IF_ERROR(columnGeotransform(*georef).status());
    SurfaceGrid grid;
    grid.width = extent.width;
    grid.height = extent.height;
    grid.z.assign(extent.runs.size(), std::numeric_limits<double>::quiet_NaN());
    const std::vector<uint32_t>& h = side == SurfaceSide::kTop ? extent.top : extent.bottom;
    for (uint32_t y = 0; y < extent.height; ++y)
        for (uint32_t x = 0; x < extent.width; ++x) {
            const uint64_t c = extent.index(x, y);
            if (!extent.runs[c]) continue;
            grid.z[c] = georef ? voxelToCrs(*georef, {x + 0.5, y + 0.5, double(h[c])})[2] : double(h[c]);
        }
    return grid;
}

Expected<SurfaceGrid> layerSurface(const QuadStack& q, uint32_t value, SurfaceSide side, Occurrence occurrence) {
    QS_ASSIGN_OR_RETURN(UnitExtent ext, unitExtent(q, value, occurrence));
    return surfaceGrid(ext, side);
}

Expected<SurfaceGrid> layerSurfaceWorld(const QuadStack& q, uint32_t value, SurfaceSide side, Occurrence occurrence) {
    if (!q.georef()) return Status(ErrorCode::kInvalidArgument, "the QuadStack has no georeference");
    QS_ASSIGN_OR_RETURN(UnitExtent ext, unitExtent(q, value, occurrence));
    return surfaceGrid(ext, side, &*q.georef());
}

}  // namespace qs
