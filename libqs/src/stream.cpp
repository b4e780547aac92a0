// Streaming decode (qs/stream.h): the tile decoder behind every dense decode.
//
// Per xy tile of the box, one depth-first walk of the nodes that meet the tile keeps the
// path in `levels`; at each node the tops of its intervals are decoded over the node ∩
// tile only (whole rectangles through the codec's block decoder, not sample by sample),
// and at each leaf every column of the leaf ∩ tile is turned into its runs with the
// same rules as QuadStack::columnRange (first interval whose top is above the range's
// bottom, wildcards resolved by the child on the path, zero-thickness intervals skipped).
// The runs are then written plane by plane, row by row, into the x-fastest output: the
// stores are sequential, where a column-by-column fill strides a whole plane per voxel.
#include "qs/stream.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "qs/codec.h"
#include "qs/detail/parallel.h"

namespace qs {

namespace {

using layout::Rect;

constexpr uint32_t kTileW = 128, kTileH = 32;

Rect intersect(const Rect& a, const Rect& b) {
    const uint32_t x0 = std::max(a.x0, b.x0), y0 = std::max(a.y0, b.y0);
    const uint32_t x1 = std::min(a.x0 + a.w, b.x0 + b.w), y1 = std::min(a.y0 + a.h, b.y0 + b.h);
    if (x1 <= x0 || y1 <= y0) return Rect{x0, y0, 0, 0};
    return Rect{x0, y0, x1 - x0, y1 - y0};
}

// Decodes the local rectangle `r` of a heightfield (owner w × h) of a loaded or built
// QuadStack: its payloads were validated at load, or are valid by construction.
void decodeHfRect(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t h,
                  const Rect& r, uint32_t* out) {
    switch (static_cast<layout::HfCodec>(rec.codec)) {
        case layout::HfCodec::kConstant: std::fill(out, out + r.area(), rec.base); return;
        case layout::HfCodec::kRaw16:
            for (uint32_t y = 0; y < r.h; ++y) {
                const uint8_t* row = payload + 2 * (uint64_t(r.y0 + y) * w + r.x0);
                uint32_t* o = out + uint64_t(y) * r.w;
                for (uint32_t x = 0; x < r.w; ++x) {
                    uint16_t v;
                    std::memcpy(&v, row + 2 * x, 2);
                    o[x] = rec.base + v;
                }
            }
            return;
        case layout::HfCodec::kRaw32:
            for (uint32_t y = 0; y < r.h; ++y)
                std::memcpy(out + uint64_t(y) * r.w, payload + 4 * (uint64_t(r.y0 + y) * w + r.x0), 4 * size_t(r.w));
            return;
        case layout::HfCodec::kBlock: detail::blockDecodeRect(rec, payload, w, h, r, out); return;
        default:  // codecs with random access only
            for (uint32_t y = 0; y < r.h; ++y)
                for (uint32_t x = 0; x < r.w; ++x)
                    out[uint64_t(y) * r.w + x] = heightfieldSample(rec, payload, w, r.x0 + x, r.y0 + y);
            return;
    }
}

struct Level {
    uint32_t node = 0;
    Rect r{}, q{};  // node rectangle, and its part inside the tile
    uint32_t b = 0, e = 0;
    std::vector<uint32_t> storage;   // decoded tops, (e - b) × q.area()
    std::vector<uint32_t> consts;    // inline tops
    std::vector<const uint32_t*> ptr;
    std::vector<uint32_t> stride;    // 1: per column, 0: constant
};

// Per-thread scratch of the tile decoder (kept between tiles).
struct Scratch {
    Level levels[layout::kMaxDepth];
    std::vector<ColumnRun> runs;
    std::vector<uint32_t> colOff, colCnt;  // per tile column (row-major in the tile)
};

class TileDecoder {
public:
    TileDecoder(const QuadStack& q, Scratch& s) : mQ(q), mSec(q.sections()), mS(s) {
        mFill = q.nodata().value_or(0);
    }

    // Runs of every column of tile × [z0, z1): after it, column (x, y) of the tile has
    // runs mS.runs[colOff[i], colOff[i] + colCnt[i]) with i = (y - tile.y0) * tile.w +
    // (x - tile.x0), contiguous from z0 to z1.
    void columns(const Rect& tile, uint32_t z0, uint32_t z1) {
        mTile = tile;
        mZ0 = z0;
        mZ1 = z1;
        mS.runs.clear();
        mS.colOff.assign(size_t(tile.area()), 0);
        mS.colCnt.assign(size_t(tile.area()), 0);
        if (mSec.nodes.size() < 2) {  // no tree: every voxel is fill
            for (uint64_t i = 0; i < tile.area(); ++i) {
                mS.colOff[i] = uint32_t(mS.runs.size());
                mS.colCnt[i] = 1;
                mS.runs.push_back({mFill, z0, z1});
            }
            return;
        }
        Level& root = mS.levels[0];
        root.node = 0;
        root.r = {0, 0, mQ.dims().w, mQ.dims().h};
        root.q = intersect(root.r, tile);
        walk(0);
    }

    // Per row of the tile and per segment of up to 32 columns: the segment's values for
    // the current plane are kept in `val`; a plane where no column of the segment starts
    // a new run (z below the segment's next run top) is one copy of `val`. Only at a run
    // top are the segment's columns looked at.
    template <typename T>
    void fill(const Box& box, uint8_t* out) const {
        constexpr uint32_t kSeg = 32;
        const uint32_t bw = box.x1 - box.x0, bh = box.y1 - box.y0;
        const uint64_t plane = uint64_t(bw) * bh;
        const uint32_t tw = mTile.w;
        uint32_t cur[kSeg], top[kSeg];
        T val[kSeg];
        const ColumnRun* runs = mS.runs.data();
        for (uint32_t ty = 0; ty < mTile.h; ++ty) {
            for (uint32_t s0 = 0; s0 < tw; s0 += kSeg) {
                const uint32_t n = std::min(kSeg, tw - s0);
                const uint32_t* off = mS.colOff.data() + size_t(ty) * tw + s0;
                uint32_t next = UINT32_MAX;
                for (uint32_t x = 0; x < n; ++x) {
                    cur[x] = off[x];
                    top[x] = runs[off[x]].top;
                    val[x] = T(runs[off[x]].value);
                    next = std::min(next, top[x]);
                }
                T* dst = reinterpret_cast<T*>(out) + uint64_t(mTile.y0 + ty - box.y0) * bw + (mTile.x0 + s0 - box.x0);
                for (uint32_t z = mZ0; z < mZ1; ++z, dst += plane) {
                    if (z >= next) [[unlikely]] {
                        next = UINT32_MAX;
                        for (uint32_t x = 0; x < n; ++x) {
                            if (z >= top[x]) {
                                uint32_t c = cur[x];
                                do ++c;
                                while (z >= runs[c].top);
                                cur[x] = c;
                                top[x] = runs[c].top;
                                val[x] = T(runs[c].value);
                            }
                            next = std::min(next, top[x]);
                        }
                    }
                    std::memcpy(dst, val, n * sizeof(T));
                }
            }
        }
    }

    const Scratch& scratch() const { return mS; }

private:
    void decodeTops(uint32_t d) {
        Level& L = mS.levels[d];
        const uint32_t m = L.e - L.b;
        const uint64_t area = L.q.area();
        L.consts.resize(m);
        L.ptr.resize(m);
        L.stride.resize(m);
        uint32_t stored = 0;
        for (uint32_t k = 0; k < m; ++k)
            if (!(mSec.intervals[L.b + k].top & layout::kInlineTop)) ++stored;
        L.storage.resize(size_t(stored * area));
        uint32_t s = 0;
        for (uint32_t k = 0; k < m; ++k) {
            const uint32_t t = mSec.intervals[L.b + k].top;
            if (t & layout::kInlineTop) {
                L.consts[k] = t & layout::kMaxInlineHeight;
                L.ptr[k] = &L.consts[k];
                L.stride[k] = 0;
                continue;
            }
            const layout::HeightfieldRecord& rec = mSec.heightfields[t];
            uint32_t* dst = L.storage.data() + size_t(s++) * area;
            if (rec.depth > d) {  // not on the path (rejected at load): read as 0
                std::fill(dst, dst + area, 0u);
            } else {
                const Rect& owner = mS.levels[rec.depth].r;
                const Rect local{L.q.x0 - owner.x0, L.q.y0 - owner.y0, L.q.w, L.q.h};
                decodeHfRect(rec, mSec.heightfieldData.data() + rec.offset, owner.w, owner.h, local, dst);
            }
            L.ptr[k] = dst;
            L.stride[k] = 1;
        }
    }

    void walk(uint32_t d) {
        Level& L = mS.levels[d];
        L.b = mSec.nodes[L.node].firstInterval;
        L.e = mSec.nodes[L.node + 1].firstInterval;
        decodeTops(d);
        const uint32_t child = mSec.nodes[L.node].firstChild;
        if (child == 0 || d + 1 >= layout::kMaxDepth) {
            mLeafDepth = d;
            for (uint32_t y = L.q.y0; y < L.q.y0 + L.q.h; ++y)
                for (uint32_t x = L.q.x0; x < L.q.x0 + L.q.w; ++x) column(x, y);
            return;
        }
        const uint32_t n = layout::childCount(L.r);
        for (uint32_t c = 0; c < n; ++c) {
            const Rect cr = layout::childRect(L.r, c);
            const Rect cq = intersect(cr, mTile);
            if (!cq.w) continue;
            Level& C = mS.levels[d + 1];
            C.node = child + c;
            C.r = cr;
            C.q = cq;
            walk(d + 1);
        }
    }

    void push(uint32_t value, uint32_t bottom, uint32_t top) {
        if (bottom > mLast) push(mFill, mLast, bottom);  // a gap (only in a damaged file)
        if (mCount && mS.runs.back().value == value && mS.runs.back().top == bottom) {
            mS.runs.back().top = top;
        } else {
            mS.runs.push_back({value, bottom, top});
            ++mCount;
        }
        mLast = top;
    }

    void column(uint32_t x, uint32_t y) {
        const size_t i = size_t(y - mTile.y0) * mTile.w + (x - mTile.x0);
        mS.colOff[i] = uint32_t(mS.runs.size());
        mCount = 0;
        mLast = mZ0;
        visit(0, x, y, mZ0, mZ1);
        if (mLast < mZ1) push(mFill, mLast, mZ1);
        mS.colCnt[i] = mCount;
    }

    void visit(uint32_t d, uint32_t x, uint32_t y, uint32_t lo, uint32_t hi) {
        const Level& L = mS.levels[d];
        const uint32_t m = L.e - L.b;
        if (m == 0) {
            if (d < mLeafDepth) visit(d + 1, x, y, lo, hi);
            return;
        }
        const uint64_t li = uint64_t(y - L.q.y0) * L.q.w + (x - L.q.x0);
        auto topOf = [&](uint32_t k) { return L.ptr[k][li * L.stride[k]]; };
        uint32_t first = 0, last = m;
        while (first < last) {
            const uint32_t mid = first + (last - first) / 2;
            if (topOf(mid) > lo)
                last = mid;
            else
                first = mid + 1;
        }
        uint32_t bottom = lo;
        const layout::Interval* iv = mSec.intervals.data() + L.b;
        for (uint32_t k = first; k < m && bottom < hi; ++k) {
            const uint32_t top = std::min(topOf(k), hi);
            if (top <= bottom) continue;
            if (layout::isBrickAttr(iv[k].attr)) {
                mRuns.clear();
                mQ.appendBrickRuns(iv[k].attr, L.r, x, y, bottom, top, mRuns);
                for (const ColumnRun& r : mRuns) push(r.value, r.bottom, r.top);
            } else if (iv[k].attr != layout::kWildcard) {
                push(iv[k].attr < mSec.palette.size() ? mSec.palette[iv[k].attr] : mFill, bottom, top);
            } else if (d < mLeafDepth) {
                visit(d + 1, x, y, bottom, top);
            }
            bottom = top;
        }
    }

    const QuadStack& mQ;
    const QuadStackSections& mSec;
    Scratch& mS;
    Rect mTile{};
    uint32_t mZ0 = 0, mZ1 = 0, mFill = 0, mLeafDepth = 0;
    uint32_t mCount = 0, mLast = 0;
    std::vector<ColumnRun> mRuns;  // a brick piece's runs
};

Scratch& threadScratch() {
    thread_local Scratch s;
    return s;
}

Status checkBox(const Box& box, const Dims& d) {
    if (box.x0 >= box.x1 || box.y0 >= box.y1 || box.z0 >= box.z1 || box.x1 > d.w || box.y1 > d.h || box.z1 > d.d)
        return {ErrorCode::kOutOfRange, "box [" + std::to_string(box.x0) + "," + std::to_string(box.x1) + ")x[" +
                                            std::to_string(box.y0) + "," + std::to_string(box.y1) + ")x[" +
                                            std::to_string(box.z0) + "," + std::to_string(box.z1) +
                                            ") is empty or outside the volume"};
    return Status::ok();
}

}  // namespace

Status decodeBoxTiled(const QuadStack& q, const Box& box, void* out, size_t outBytes, unsigned threads) {
    QS_RETURN_IF_ERROR(checkBox(box, q.dims()));
    const uint64_t need = box.dims().voxels() * attrBytes(q.type());
    if (outBytes < need)
        return {ErrorCode::kInvalidArgument,
                "output buffer of " + std::to_string(outBytes) + " bytes, need " + std::to_string(need)};
    const uint32_t bw = box.x1 - box.x0, bh = box.y1 - box.y0;
    const uint32_t tx = (bw + kTileW - 1) / kTileW, ty = (bh + kTileH - 1) / kTileH;
    auto* bytes = static_cast<uint8_t*>(out);
    detail::parallelFor(uint64_t(tx) * ty, threads, [&](uint64_t t) {
        const uint32_t x0 = box.x0 + uint32_t(t % tx) * kTileW, y0 = box.y0 + uint32_t(t / tx) * kTileH;
        const Rect tile{x0, y0, std::min(kTileW, box.x1 - x0), std::min(kTileH, box.y1 - y0)};
        TileDecoder dec(q, threadScratch());
        dec.columns(tile, box.z0, box.z1);
        switch (q.type()) {
            case AttrType::kU8: dec.fill<uint8_t>(box, bytes); break;
            case AttrType::kU16: dec.fill<uint16_t>(box, bytes); break;
            case AttrType::kU32: dec.fill<uint32_t>(box, bytes); break;
        }
    });
    return Status::ok();
}

Expected<Volume> decodeChecked(const QuadStack& q, const Box& box, uint64_t maxBytes, unsigned threads) {
    QS_RETURN_IF_ERROR(checkBox(box, q.dims()));
    const Dims bd = box.dims();
    const uint64_t need = bd.voxels() * attrBytes(q.type());
    if (need > maxBytes)
        return Status(ErrorCode::kLimitExceeded,
                      "decoding " + std::to_string(bd.w) + "x" + std::to_string(bd.h) + "x" + std::to_string(bd.d) +
                          " " + std::string(attrTypeName(q.type())) + " voxels needs " + std::to_string(need) +
                          " bytes, above the in-memory decode limit of " + std::to_string(maxBytes) +
                          " bytes (raise the limit, or decode in bands)");
    VolumeDesc desc = q.desc();
    desc.dims = bd;
    QS_ASSIGN_OR_RETURN(Volume v, Volume::create(desc));
    QS_RETURN_IF_ERROR(decodeBoxTiled(q, box, v.data(), v.byteSize(), threads));
    return v;
}

Status decodeBands(const QuadStack& q, const Box& box, const StreamDecodeOptions& options, const BandSink& sink) {
    QS_RETURN_IF_ERROR(checkBox(box, q.dims()));
    const Dims bd = box.dims();
    const uint64_t rowBytes = uint64_t(bd.w) * bd.d * attrBytes(q.type());
    // Whole tiles per band where the budget allows, so that no tile is split.
    uint64_t rows = std::max<uint64_t>(1, options.bandBytes / rowBytes);
    if (rows >= kTileH) rows -= rows % kTileH;
    rows = std::min<uint64_t>(rows, bd.h);
    std::vector<uint8_t> buffer;
    try {
        buffer.resize(size_t(rows * rowBytes));
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "cannot allocate a decode band of " + std::to_string(rows * rowBytes) + " bytes");
    }
    const uint64_t total = bd.voxels();
    uint64_t done = 0;
    if (options.progress) options.progress(0, total);
    for (uint32_t y0 = box.y0; y0 < box.y1; y0 += uint32_t(rows)) {
        const uint32_t y1 = uint32_t(std::min<uint64_t>(box.y1, y0 + rows));
        const Box band{box.x0, y0, box.z0, box.x1, y1, box.z1};
        const size_t bytes = size_t(band.dims().voxels() * attrBytes(q.type()));
        QS_RETURN_IF_ERROR(decodeBoxTiled(q, band, buffer.data(), bytes, options.threads));
        QS_RETURN_IF_ERROR(sink(band, buffer.data()));
        done += band.dims().voxels();
        if (options.progress) options.progress(done, total);
    }
    return Status::ok();
}

Expected<Sbr> extractSbr(const QuadStack& q, unsigned threads, const ProgressFn& progress) {
    const Dims dims = q.dims();
    QS_RETURN_IF_ERROR(checkDims(dims, q.type()));
    const uint32_t tx = (dims.w + kTileW - 1) / kTileW, ty = (dims.h + kTileH - 1) / kTileH;
    // Tiles are decoded a row of tiles at a time (several rows when a row is narrow) and
    // their runs appended column by column in row-major order.
    const uint32_t rowsPerGroup = std::max<uint32_t>(1, 64 / tx);
    std::vector<uint64_t> starts;
    std::vector<uint32_t> attrs, tops;
    try {
        starts.reserve(size_t(dims.columns() + 1));
        starts.push_back(0);
        struct TileRuns {
            Rect tile{};
            std::vector<ColumnRun> runs;
            std::vector<uint32_t> off, cnt;
        };
        std::vector<TileRuns> group;
        if (progress) progress(0, dims.columns());
        for (uint32_t gy = 0; gy < ty; gy += rowsPerGroup) {
            const uint32_t gy1 = std::min(ty, gy + rowsPerGroup);
            const uint64_t n = uint64_t(gy1 - gy) * tx;
            group.resize(size_t(n));
            detail::parallelFor(n, threads, [&](uint64_t t) {
                const uint32_t x0 = uint32_t(t % tx) * kTileW, y0 = (gy + uint32_t(t / tx)) * kTileH;
                const Rect tile{x0, y0, std::min(kTileW, dims.w - x0), std::min(kTileH, dims.h - y0)};
                TileDecoder dec(q, threadScratch());
                dec.columns(tile, 0, dims.d);
                TileRuns& r = group[size_t(t)];
                r.tile = tile;
                r.runs = dec.scratch().runs;
                r.off = dec.scratch().colOff;
                r.cnt = dec.scratch().colCnt;
            });
            for (uint32_t row = gy; row < gy1; ++row) {
                const uint32_t yEnd = std::min(dims.h, (row + 1) * kTileH);
                for (uint32_t y = row * kTileH; y < yEnd; ++y)
                    for (uint32_t t = 0; t < tx; ++t) {
                        const TileRuns& r = group[size_t(row - gy) * tx + t];
                        const size_t base = size_t(y - r.tile.y0) * r.tile.w;
                        for (uint32_t x = 0; x < r.tile.w; ++x) {
                            const ColumnRun* c = r.runs.data() + r.off[base + x];
                            for (uint32_t k = 0; k < r.cnt[base + x]; ++k) {
                                attrs.push_back(c[k].value);
                                tops.push_back(c[k].top);
                            }
                            starts.push_back(attrs.size());
                        }
                    }
            }
            if (progress) progress(std::min<uint64_t>(dims.columns(), uint64_t(gy1) * kTileH * dims.w), dims.columns());
        }
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory while extracting the runs of the QuadStack");
    }
    VolumeDesc desc = q.desc();
    return Sbr::fromArrays(desc, std::move(starts), std::move(attrs), std::move(tops));
}

Status QuadStackSlabSource::read(uint32_t z0, uint32_t nz, void* out) {
    const Dims& d = mQs->dims();
    const Box box{0, 0, z0, d.w, d.h, z0 + nz};
    return decodeBoxTiled(*mQs, box, out, size_t(box.dims().voxels() * attrBytes(mQs->type())), mThreads);
}

}  // namespace qs
