// Stack-Based Representation (paper §4): per-column run-length encoding along z.
//
// The builder consumes z-slabs and scans each xy plane row by row (contiguous
// memory), keeping one "current attribute" per column; a change of value closes a run.
// Closed runs are appended to per-row-block buffers as (column, attribute, top) in z
// order, and finish() scatters them by column with a counting sort, which preserves the
// bottom-up order. Everything is O(voxels) and parallel over row blocks.
#include "qs/sbr.h"

#include <algorithm>
#include <cstring>
#include <deque>
#include <string>

#include "qs/detail/parallel.h"

namespace qs {

namespace {

template <typename T>
inline uint32_t load(const uint8_t* p, uint64_t i) {
    T v;
    std::memcpy(&v, p + i * sizeof(T), sizeof(T));
    return v;
}

}  // namespace

struct SbrBuilder::Impl {
    struct Entry {
        uint32_t column;  // index within the block
        uint32_t attr;
        uint32_t top;
    };
    VolumeDesc desc;
    SbrOptions options;
    uint32_t zFed = 0;
    uint32_t rowsPerBlock = 1;
    uint32_t numBlocks = 0;
    std::vector<uint32_t> current;  // attribute of the open run, per column
    // Closed runs per block of rows, in scan order. A deque grows in fixed chunks: no
    // doubling reallocation that would hold up to twice the runs (and copy them) while
    // a block grows.
    std::vector<std::deque<Entry>> blocks;

    template <typename T>
    void scan(const uint8_t* data, uint32_t nz) {
        const uint32_t w = desc.dims.w, h = desc.dims.h;
        const uint64_t plane = uint64_t(w) * h;
        detail::parallelFor(numBlocks, options.threads, [&](uint64_t b) {
            const uint32_t y0 = uint32_t(b) * rowsPerBlock;
            const uint32_t y1 = std::min(h, y0 + rowsPerBlock);
            const uint64_t colBase = uint64_t(y0) * w;
            auto& out = blocks[b];
            for (uint32_t z = 0; z < nz; ++z) {
                const uint32_t zAbs = zFed + z;
                for (uint32_t y = y0; y < y1; ++y) {
                    const uint64_t rowCol = uint64_t(y) * w;
                    const uint8_t* row = data + (uint64_t(z) * plane + rowCol) * sizeof(T);
                    uint32_t* cur = current.data() + rowCol;
                    if (zAbs == 0) {
                        for (uint32_t x = 0; x < w; ++x) cur[x] = load<T>(row, x);
                        continue;
                    }
                    for (uint32_t x = 0; x < w; ++x) {
                        const uint32_t v = load<T>(row, x);
                        if (v != cur[x]) {
                            out.push_back({uint32_t(rowCol + x - colBase), cur[x], zAbs});
                            cur[x] = v;
                        }
                    }
                }
            }
        });
    }
};

SbrBuilder::SbrBuilder(const VolumeDesc& desc, SbrOptions options) : mImpl(std::make_unique<Impl>()) {
    mImpl->desc = desc;
    mImpl->options = options;
    const uint32_t h = std::max<uint32_t>(desc.dims.h, 1);
    const uint32_t wantBlocks = std::min<uint32_t>(h, 16 * detail::resolveThreads(options.threads));
    mImpl->rowsPerBlock = (h + wantBlocks - 1) / wantBlocks;
    mImpl->numBlocks = (h + mImpl->rowsPerBlock - 1) / mImpl->rowsPerBlock;
}

SbrBuilder::~SbrBuilder() = default;

Status SbrBuilder::addSlab(const void* data, uint32_t nz) {
    Impl& m = *mImpl;
    if (m.zFed == 0 && m.current.empty()) {
        QS_RETURN_IF_ERROR(checkDims(m.desc.dims, m.desc.type));
        try {
            m.current.assign(size_t(m.desc.dims.columns()), 0);
            m.blocks.resize(m.numBlocks);
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate SBR column state"};
        }
    }
    if (uint64_t(m.zFed) + nz > m.desc.dims.d)
        return {ErrorCode::kInvalidArgument, "SBR builder fed " + std::to_string(uint64_t(m.zFed) + nz) +
                                                 " planes, volume depth is " + std::to_string(m.desc.dims.d)};
    const auto* p = static_cast<const uint8_t*>(data);
    try {
        switch (m.desc.type) {
            case AttrType::kU8: m.scan<uint8_t>(p, nz); break;
            case AttrType::kU16: m.scan<uint16_t>(p, nz); break;
            case AttrType::kU32: m.scan<uint32_t>(p, nz); break;
        }
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "out of memory while building the SBR"};
    }
    m.zFed += nz;
    return Status::ok();
}

Expected<Sbr> SbrBuilder::finish() {
    Impl& m = *mImpl;
    if (m.zFed != m.desc.dims.d)
        return Status(ErrorCode::kInvalidArgument, "SBR builder got " + std::to_string(m.zFed) + " of " +
                                                       std::to_string(m.desc.dims.d) + " planes");
    const uint32_t w = m.desc.dims.w, d = m.desc.dims.d;
    const uint64_t columns = m.desc.dims.columns();
    Sbr sbr;
    sbr.mDesc = m.desc;
    try {
        sbr.mColStart.assign(columns + 1, 0);
        // Count runs per column: closed runs plus the final open one.
        detail::parallelFor(m.numBlocks, m.options.threads, [&](uint64_t b) {
            const uint64_t colBase = uint64_t(b) * m.rowsPerBlock * w;
            const uint64_t colEnd = std::min<uint64_t>(columns, colBase + uint64_t(m.rowsPerBlock) * w);
            for (uint64_t c = colBase; c < colEnd; ++c) sbr.mColStart[c + 1] = 1;
            for (const auto& e : m.blocks[b]) ++sbr.mColStart[colBase + e.column + 1];
        });
        for (uint64_t c = 0; c < columns; ++c) sbr.mColStart[c + 1] += sbr.mColStart[c];
        const uint64_t total = sbr.mColStart[columns];
        sbr.mAttr.resize(total);
        sbr.mTop.resize(total);
        detail::parallelFor(m.numBlocks, m.options.threads, [&](uint64_t b) {
            const uint64_t colBase = uint64_t(b) * m.rowsPerBlock * w;
            const uint64_t colEnd = std::min<uint64_t>(columns, colBase + uint64_t(m.rowsPerBlock) * w);
            std::vector<uint64_t> cursor(sbr.mColStart.begin() + colBase, sbr.mColStart.begin() + colEnd);
            for (const auto& e : m.blocks[b]) {
                const uint64_t pos = cursor[e.column]++;
                sbr.mAttr[pos] = e.attr;
                sbr.mTop[pos] = e.top;
            }
            std::deque<Impl::Entry>().swap(m.blocks[b]);
            for (uint64_t c = colBase; c < colEnd; ++c) {
                const uint64_t pos = cursor[c - colBase];
                sbr.mAttr[pos] = m.current[c];
                sbr.mTop[pos] = d;
            }
        });
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory while finishing the SBR");
    }
    std::vector<uint32_t>().swap(m.current);
    return sbr;
}

namespace {

// Whole volume in memory: two passes (count runs per column, then fill them in place)
// need no intermediate buffer, so peak memory is the SBR itself.
template <typename T>
Status buildDirect(const VolumeView& v, const SbrOptions& options, std::vector<uint64_t>& colStart,
                   std::vector<uint32_t>& attr, std::vector<uint32_t>& top) {
    const uint32_t w = v.dims().w, h = v.dims().h, d = v.dims().d;
    const uint64_t plane = v.dims().columns();
    const uint8_t* data = v.data();
    const uint32_t blocks = std::min<uint32_t>(h, 16 * detail::resolveThreads(options.threads));
    const uint32_t rowsPerBlock = (h + blocks - 1) / blocks;
    colStart.assign(plane + 1, 0);
    // Pass 1: runs per column (colStart[c + 1] holds the count of column c).
    detail::parallelFor((h + rowsPerBlock - 1) / rowsPerBlock, options.threads, [&](uint64_t b) {
        const uint32_t y0 = uint32_t(b) * rowsPerBlock, y1 = std::min(h, y0 + rowsPerBlock);
        const uint64_t c0 = uint64_t(y0) * w, n = uint64_t(y1 - y0) * w;
        std::vector<uint32_t> cur(n);
        uint64_t* count = colStart.data() + c0 + 1;
        for (uint64_t i = 0; i < n; ++i) {
            cur[i] = load<T>(data, c0 + i);
            count[i] = 1;
        }
        for (uint32_t z = 1; z < d; ++z) {
            const uint64_t base = uint64_t(z) * plane + c0;
            for (uint64_t i = 0; i < n; ++i) {
                const uint32_t val = load<T>(data, base + i);
                if (val != cur[i]) {
                    cur[i] = val;
                    ++count[i];
                }
            }
        }
    });
    for (uint64_t c = 0; c < plane; ++c) colStart[c + 1] += colStart[c];
    try {
        attr.resize(colStart[plane]);
        top.resize(colStart[plane]);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "cannot allocate the SBR"};
    }
    // Pass 2: fill.
    detail::parallelFor((h + rowsPerBlock - 1) / rowsPerBlock, options.threads, [&](uint64_t b) {
        const uint32_t y0 = uint32_t(b) * rowsPerBlock, y1 = std::min(h, y0 + rowsPerBlock);
        const uint64_t c0 = uint64_t(y0) * w, n = uint64_t(y1 - y0) * w;
        std::vector<uint32_t> cur(n);
        std::vector<uint64_t> cursor(colStart.begin() + c0, colStart.begin() + c0 + n);
        for (uint64_t i = 0; i < n; ++i) cur[i] = load<T>(data, c0 + i);
        for (uint32_t z = 1; z < d; ++z) {
            const uint64_t base = uint64_t(z) * plane + c0;
            for (uint64_t i = 0; i < n; ++i) {
                const uint32_t val = load<T>(data, base + i);
                if (val != cur[i]) {
                    attr[cursor[i]] = cur[i];
                    top[cursor[i]++] = z;
                    cur[i] = val;
                }
            }
        }
        for (uint64_t i = 0; i < n; ++i) {
            attr[cursor[i]] = cur[i];
            top[cursor[i]] = d;
        }
    });
    return Status::ok();
}

}  // namespace

Expected<Sbr> buildSbr(const VolumeView& volume, const SbrOptions& options) {
    if (!volume.data()) return Status(ErrorCode::kInvalidArgument, "volume has no data");
    QS_RETURN_IF_ERROR(checkDims(volume.dims(), volume.type()));
    Sbr sbr;
    sbr.mDesc = volume.desc();
    try {
        switch (volume.type()) {
            case AttrType::kU8: QS_RETURN_IF_ERROR(buildDirect<uint8_t>(volume, options, sbr.mColStart, sbr.mAttr, sbr.mTop)); break;
            case AttrType::kU16: QS_RETURN_IF_ERROR(buildDirect<uint16_t>(volume, options, sbr.mColStart, sbr.mAttr, sbr.mTop)); break;
            case AttrType::kU32: QS_RETURN_IF_ERROR(buildDirect<uint32_t>(volume, options, sbr.mColStart, sbr.mAttr, sbr.mTop)); break;
        }
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory while building the SBR");
    }
    return sbr;
}

Expected<Sbr> Sbr::fromArrays(const VolumeDesc& desc, std::vector<uint64_t> columnStarts, std::vector<uint32_t> attrs,
                              std::vector<uint32_t> tops, bool allowEmptyRuns) {
    QS_RETURN_IF_ERROR(checkDims(desc.dims, desc.type));
    const uint64_t columns = desc.dims.columns();
    auto bad = [](const std::string& what) { return Status(ErrorCode::kInvalidArgument, "SBR arrays: " + what); };
    if (columnStarts.size() != columns + 1 || columnStarts[0] != 0 || attrs.size() != tops.size() ||
        columnStarts[columns] != attrs.size())
        return bad("sizes do not match " + std::to_string(columns) + " columns");
    const uint32_t maxValue = uint32_t(attrMaxValue(desc.type));
    for (uint64_t c = 0; c < columns; ++c) {
        const uint64_t b = columnStarts[c], e = columnStarts[c + 1];
        if (e <= b || e > attrs.size()) return bad("column " + std::to_string(c) + " has no runs");
        if (tops[e - 1] != desc.dims.d) return bad("column " + std::to_string(c) + " does not end at d");
        for (uint64_t r = b; r < e; ++r) {
            if (attrs[r] > maxValue) return bad("column " + std::to_string(c) + ": value does not fit the type");
            if (r > b && (tops[r] < tops[r - 1] + (allowEmptyRuns ? 0 : 1) || attrs[r] == attrs[r - 1]))
                return bad("column " + std::to_string(c) + ": runs are empty, unordered or not maximal");
        }
        if (tops[b] == 0 && !allowEmptyRuns) return bad("column " + std::to_string(c) + ": empty first run");
    }
    Sbr sbr;
    sbr.mDesc = desc;
    sbr.mColStart = std::move(columnStarts);
    sbr.mAttr = std::move(attrs);
    sbr.mTop = std::move(tops);
    return sbr;
}

uint32_t Sbr::maxRuns() const {
    uint32_t m = 0;
    for (uint64_t c = 0; c + 1 < mColStart.size(); ++c) m = std::max(m, runCount(c));
    return m;
}

uint32_t Sbr::sample(uint32_t x, uint32_t y, uint32_t z) const {
    const uint64_t c = columnIndex(x, y);
    const uint32_t* b = mTop.data() + mColStart[c];
    const uint32_t* e = mTop.data() + mColStart[c + 1];
    const uint32_t* it = std::upper_bound(b, e, z);
    return mAttr[size_t(it - mTop.data())];
}

uint64_t Sbr::compactBytes() const {
    const uint64_t runs = totalRuns();
    const uint64_t offsetBytes = runs < (uint64_t(1) << 32) ? 4 : 8;
    const uint64_t topBytes = mDesc.dims.d <= 0xFFFF ? 2 : 4;
    return (mDesc.dims.columns() + 1) * offsetBytes + runs * (attrBytes(mDesc.type) + topBytes);
}

uint64_t Sbr::memoryBytes() const {
    return mColStart.size() * sizeof(uint64_t) + (mAttr.size() + mTop.size()) * sizeof(uint32_t);
}

Expected<Volume> Sbr::decode() const {
    QS_ASSIGN_OR_RETURN(Volume v, Volume::create(mDesc));
    const uint64_t plane = mDesc.dims.columns();
    for (uint64_t c = 0; c < plane; ++c) {
        uint32_t z = 0;
        for (uint64_t r = mColStart[c]; r < mColStart[c + 1]; ++r) {
            for (; z < mTop[r]; ++z) v.set(uint64_t(z) * plane + c, mAttr[r]);
        }
    }
    return v;
}

}  // namespace qs
