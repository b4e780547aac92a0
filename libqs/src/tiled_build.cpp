// Tiled build (qs/tiled.h): tiles built independently, assembled into one file.
//
// Relocation of tile t (its own .qs: node 0 the tile root, nodes 1.. its subtree,
// breadth-first, root intervals first):
//   node    tile root -> U + t; subtree node i >= 1 -> nodeBase[t] + i - 1
//   gstack  root intervals -> rootBase[t] + j; the rest -> subBase[t] + j - rootCount[t]
//   records j -> hfBase[t] + j, depth + k, payload offset + dataBase[t]
//   attrs   tile palette index -> index in the union palette
// where U counts the nodes above the tiles; the upper nodes have no intervals.
#include "qs/tiled.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <mutex>
#include <string>

#include "qs/detail/parallel.h"
#include "qs/io.h"

namespace qs {

namespace {

using layout::Rect;

std::string rectText(const Rect& r) {
    return std::to_string(r.w) + "x" + std::to_string(r.h) + " at (" + std::to_string(r.x0) + ", " +
           std::to_string(r.y0) + ")";
}

}  // namespace

Expected<TileGrid> tileGrid(const Dims& dims, uint32_t tile) {
    QS_RETURN_IF_ERROR(checkDims(dims, AttrType::kU8));
    if (tile < 16 || !std::has_single_bit(tile))
        return Status(ErrorCode::kInvalidArgument,
                      "tile size " + std::to_string(tile) + " must be a power of two of at least 16");
    TileGrid g;
    g.dims = dims;
    std::vector<Rect> level{Rect{0, 0, dims.w, dims.h}};
    for (;;) {
        bool small = true;
        for (const Rect& r : level) small &= r.w <= tile && r.h <= tile;
        if (small) break;
        std::vector<Rect> next;
        next.reserve(level.size() * 4);
        for (const Rect& r : level) {
            const uint32_t n = layout::childCount(r);
            for (uint32_t c = 0; c < n; ++c) next.push_back(layout::childRect(r, c));
        }
        g.upperNodes += level.size();
        ++g.depth;
        level.swap(next);
    }
    g.tiles = std::move(level);
    return g;
}

Expected<std::vector<uint8_t>> buildTile(const Sbr& sbr, const BuildOptions& options) {
    // Tiles are assembled into one tree (TileAssembler), which relocates stacks, not bricks.
    BuildOptions o = options;
    o.brickLeaves = false;
    QS_ASSIGN_OR_RETURN(QuadStack q, buildQuadStack(sbr, o));
    WriteOptions wo;
    wo.writeMipmaps = false;
    return serialize(q, wo);
}

Expected<std::vector<uint8_t>> buildTile(const VolumeView& voxels, const BuildOptions& options) {
    SbrOptions so;
    so.threads = options.threads;
    QS_ASSIGN_OR_RETURN(Sbr sbr, buildSbr(voxels, so));
    return buildTile(sbr, options);
}

TileAssembler::TileAssembler(const VolumeDesc& desc, TileGrid grid)
    : mDesc(desc), mGrid(std::move(grid)), mTiles(mGrid.tiles.size()) {}

Status TileAssembler::add(uint64_t i, std::vector<uint8_t> bytes) {
    if (i >= mTiles.size())
        return {ErrorCode::kOutOfRange, "tile " + std::to_string(i) + " of a grid of " + std::to_string(mTiles.size())};
    if (!mTiles[i].empty()) return {ErrorCode::kInvalidArgument, "tile " + std::to_string(i) + " added twice"};
    if (bytes.empty()) return {ErrorCode::kInvalidArgument, "tile " + std::to_string(i) + ": no bytes"};
    mTiles[i] = std::move(bytes);
    return Status::ok();
}

Expected<QuadStack> TileAssembler::finish() {
    const uint64_t nt = mTiles.size();
    const uint32_t k = mGrid.depth;
    for (uint64_t t = 0; t < nt; ++t)
        if (mTiles[t].empty()) return Status(ErrorCode::kInvalidArgument, "tile " + std::to_string(t) + " is missing");
    try {
        // Pass 1: parse every tile (in place), check it, count, and collect the palettes.
        std::vector<QuadStack> tiles(nt);
        std::vector<uint32_t> palette;
        for (uint64_t t = 0; t < nt; ++t) {
            const Rect& r = mGrid.tiles[t];
            const std::string what = "tile " + std::to_string(t) + " (" + rectText(r) + "): ";
            ReadOptions ro;
            auto keep = std::make_shared<std::vector<uint8_t>>(std::move(mTiles[t]));
            std::vector<uint8_t>().swap(mTiles[t]);
            auto q = readMemory(*keep, ro, nullptr, keep);
            if (!q) return q.status().withContext(what);
            const Dims& td = q->dims();
            if (td.w != r.w || td.h != r.h || td.d != mDesc.dims.d || q->type() != mDesc.type)
                return Status(ErrorCode::kInvalidArgument,
                              what + "built as " + std::to_string(td.w) + "x" + std::to_string(td.h) + "x" +
                                  std::to_string(td.d) + " " + std::string(attrTypeName(q->type())) + ", expected " +
                                  std::to_string(r.w) + "x" + std::to_string(r.h) + "x" +
                                  std::to_string(mDesc.dims.d) + " " + std::string(attrTypeName(mDesc.type)));
            if (q->brickCount())
                return Status(ErrorCode::kUnsupported, what + "tiles with brick intervals (format 1.1) are not assembled");
            for (const auto& h : q->sections().heightfields)
                if (uint32_t(h.depth) + k >= layout::kMaxDepth)
                    return Status(ErrorCode::kLimitExceeded, what + "tree too deep below depth " + std::to_string(k));
            std::vector<uint32_t> merged;
            const auto& p = q->sections().palette;
            std::set_union(palette.begin(), palette.end(), p.begin(), p.end(), std::back_inserter(merged));
            palette.swap(merged);
            tiles[t] = std::move(*q);
        }
        if (palette.size() >= layout::kWildcard)
            return Status(ErrorCode::kLimitExceeded, "too many distinct attribute values");

        // Bases.
        const uint64_t U = mGrid.upperNodes;
        uint64_t nodes = U + nt, rootIv = 0, subIv = 0, hfs = 0, data = 0;
        std::vector<uint64_t> nodeBase(nt), rootBase(nt), subBase(nt), hfBase(nt), dataBase(nt);
        for (uint64_t t = 0; t < nt; ++t) {
            const auto& s = tiles[t].sections();
            nodeBase[t] = nodes;
            nodes += s.nodes.size() - 2;  // less the sentinel and the root
            rootBase[t] = rootIv;
            rootIv += s.nodes[1].firstInterval;
            subBase[t] = subIv;
            subIv += s.intervals.size() - s.nodes[1].firstInterval;
            hfBase[t] = hfs;
            hfs += s.heightfields.size() - 1;
            dataBase[t] = data;
            data += s.heightfieldData.size();
        }
        for (uint64_t t = 0; t < nt; ++t) subBase[t] += rootIv;
        if (nodes >= layout::kWildcard || rootIv + subIv >= layout::kWildcard || hfs >= layout::kInlineTop)
            return Status(ErrorCode::kLimitExceeded, "the assembled QuadStack exceeds 2^32 nodes or intervals, or "
                                                     "2^31 heightfields");

        std::vector<layout::Node> outNodes;
        std::vector<layout::Interval> outIv;
        std::vector<layout::HeightfieldRecord> outHf;
        std::vector<uint8_t> outData;
        outNodes.reserve(size_t(nodes + 1));
        outIv.resize(size_t(rootIv + subIv));
        outHf.reserve(size_t(hfs + 1));
        outData.reserve(size_t(data));
        // Upper levels, breadth-first: node i's children follow at the next free index.
        {
            std::vector<Rect> level{Rect{0, 0, mDesc.dims.w, mDesc.dims.h}};
            uint64_t next = 1;
            for (uint32_t d = 0; d < k; ++d) {
                std::vector<Rect> children;
                for (const Rect& r : level) {
                    const uint32_t n = layout::childCount(r);
                    outNodes.push_back({uint32_t(next), 0});
                    next += n;
                    for (uint32_t c = 0; c < n; ++c) children.push_back(layout::childRect(r, c));
                }
                level.swap(children);
            }
        }
        // Tile roots, then the tiles' subtrees; records and payloads tile after tile.
        auto relocNode = [&](uint64_t t, uint32_t local) { return local ? uint32_t(nodeBase[t] + local - 1) : 0u; };
        for (uint64_t t = 0; t < nt; ++t) {
            const auto& s = tiles[t].sections();
            outNodes.push_back({relocNode(t, s.nodes[0].firstChild), uint32_t(rootBase[t])});
        }
        for (uint64_t t = 0; t < nt; ++t) {
            const auto& s = tiles[t].sections();
            const uint32_t rootCount = s.nodes[1].firstInterval;
            for (size_t i = 1; i + 1 < s.nodes.size(); ++i)
                outNodes.push_back({relocNode(t, s.nodes[i].firstChild),
                                    uint32_t(subBase[t] + s.nodes[i].firstInterval - rootCount)});
            // Palette index map of this tile.
            std::vector<uint32_t> map(s.palette.size());
            for (size_t j = 0; j < map.size(); ++j)
                map[j] = uint32_t(std::lower_bound(palette.begin(), palette.end(), s.palette[j]) - palette.begin());
            for (size_t j = 0; j < s.intervals.size(); ++j) {
                layout::Interval iv = s.intervals[j];
                if (iv.attr != layout::kWildcard) iv.attr = map[iv.attr];
                if (!(iv.top & layout::kInlineTop)) iv.top = uint32_t(hfBase[t] + iv.top);
                const uint64_t at = j < rootCount ? rootBase[t] + j : subBase[t] + j - rootCount;
                outIv[size_t(at)] = iv;
            }
            for (size_t j = 0; j + 1 < s.heightfields.size(); ++j) {
                layout::HeightfieldRecord h = s.heightfields[j];
                h.depth = uint8_t(h.depth + k);
                h.offset += dataBase[t];
                outHf.push_back(h);
            }
            outData.insert(outData.end(), s.heightfieldData.begin(), s.heightfieldData.end());
            tiles[t] = QuadStack();  // release the tile's bytes
        }
        outNodes.push_back({0, uint32_t(outIv.size())});
        outHf.push_back({0, 0, 0, 0, 0, outData.size()});
        return QuadStack::fromArrays(mDesc, std::move(outNodes), std::move(outIv), std::move(outHf),
                                     std::move(outData), std::move(palette));
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory while assembling the tiles");
    }
}

Expected<QuadStack> buildTiled(const VolumeDesc& desc, const TileReader& reader, const TiledBuildOptions& options) {
    QS_RETURN_IF_ERROR(checkDims(desc.dims, desc.type));
    QS_ASSIGN_OR_RETURN(TileGrid grid, tileGrid(desc.dims, options.tile));
    const uint64_t nt = grid.tiles.size();
    TileAssembler assembler(desc, grid);
    std::mutex mu;
    std::vector<Status> errors(nt);
    std::atomic<uint64_t> done{0};
    std::atomic<bool> failed{false};
    if (options.progress) options.progress(0, nt);
    // Tiles are claimed in order and each reports when it is done; progress is reported
    // from the worker that finishes a tile, under the lock (the caller's callback is not
    // required to be thread-safe).
    detail::parallelFor(nt, std::max(1u, options.workers), [&](uint64_t t) {
        if (failed.load()) return;
        const Rect& r = grid.tiles[t];
        VolumeDesc td = desc;
        td.dims = Dims{r.w, r.h, desc.dims.d};
        auto v = Volume::create(td);
        if (!v) {
            errors[t] = v.status();
            failed = true;
            return;
        }
        Status s = reader(r, v->data());
        if (!s) {
            errors[t] = s.withContext("reading tile " + std::to_string(t) + " (" + rectText(r) + "): ");
            failed = true;
            return;
        }
        auto bytes = buildTile(v->view(), options.build);
        *v = Volume();
        if (!bytes) {
            errors[t] = bytes.status().withContext("building tile " + std::to_string(t) + " (" + rectText(r) + "): ");
            failed = true;
            return;
        }
        std::lock_guard<std::mutex> lock(mu);
        errors[t] = assembler.add(t, std::move(*bytes));
        const uint64_t n = ++done;
        if (options.progress) options.progress(n, nt);
    });
    for (const Status& e : errors) QS_RETURN_IF_ERROR(e);
    return assembler.finish();
}

}  // namespace qs
