// Baseline "sbr": the Stack-Based Representation (paper §4; Graciano et al. 2018), stored
// compactly. Every column (x, y) is its runs (attribute, top) bottom-up; a column offset
// table gives random access to a column, and a binary search over its tops finds the
// run holding a voxel. Built with libqs (qs::buildSbr), then packed.
//
// Payload (after the baseline header, Kind "SBR_"); arrays start at multiples of 8:
//
//   offset size                      field
//   0      8                         Num_Runs        runs over all columns (>= w·h)
//   8      1                         Offset_Bytes    4 when Num_Runs < 2^32, else 8
//   9      1                         Top_Bytes       2 when d <= 65535, else 4
//   10     6                         Reserved        zero
//   16     (w·h + 1) × Offset_Bytes  Column_Offsets  first run of column c = y·w + x;
//                                                    [0] = 0, strictly increasing,
//                                                    [w·h] = Num_Runs
//   pad    Num_Runs × Attr_Type      Attributes      per column, bottom-up
//   pad    (Num_Runs − w·h) × Top_Bytes  Tops        exclusive top of every run except
//                                                    the last of its column (whose top
//                                                    is d): strictly increasing in (0, d)
//                                                    within a column
//
// Run i of column c has attribute Attributes[off[c] + i] and, for i < n − 1, top
// Tops[off[c] − c + i]. Dropping the last top (always d) saves Top_Bytes per column.
// Memory = file payload.
#include <algorithm>

#include "baseline_file.h"
#include "baselines.h"
#include "qs/detail/bytes.h"
#include "qs/sbr.h"

namespace qs::convert::detail {

namespace {

inline uint64_t align8(uint64_t v) { return (v + 7) & ~uint64_t(7); }

class SbrRepresentation final : public PayloadRepresentation {
public:
    explicit SbrRepresentation(const RepresentationOptions& o) : PayloadRepresentation("sbr", kKindSbr, o) {}

    bool supportsRandomAccess() const override { return true; }
    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override {
        return mSample(*this, uint64_t(y) * dims().w + x, z);
    }

protected:
    Status doBuild(const VolumeView& v) override {
        SbrOptions so;
        so.threads = options().threads;
        QS_ASSIGN_OR_RETURN(Sbr sbr, buildSbr(v, so));
        const uint64_t columns = v.dims().columns(), runs = sbr.totalRuns();
        Layout l = layoutFor(columns, runs, v.dims().d, attrBytes(v.type()));
        std::vector<uint8_t> p;
        try {
            p.assign(size_t(l.total), 0);
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate " + std::to_string(l.total) + " bytes for the SBR"};
        }
        storeLe<uint64_t>(p.data(), runs);
        p[8] = uint8_t(l.offsetBytes);
        p[9] = uint8_t(l.topBytes);
        const auto& starts = sbr.columnStarts();
        const auto& attrs = sbr.attrArray();
        const auto& tops = sbr.topArray();
        for (uint64_t c = 0; c <= columns; ++c) storeWidth(p.data() + l.offsets + c * l.offsetBytes, starts[c], l.offsetBytes);
        for (uint64_t r = 0; r < runs; ++r) storeWidth(p.data() + l.attrs + r * l.attrBytes, attrs[r], l.attrBytes);
        uint64_t t = 0;
        for (uint64_t c = 0; c < columns; ++c)
            for (uint64_t r = starts[c]; r + 1 < starts[c + 1]; ++r) storeWidth(p.data() + l.tops + (t++) * l.topBytes, tops[r], l.topBytes);
        adopt(std::move(p), l);
        return Status::ok();
    }

    Status adoptPayload(std::span<const uint8_t> payload, const VolumeDesc& desc) override {
        qs::detail::ByteReader r(payload, "SBR_ payload");
        uint64_t runs = 0;
        uint8_t offsetBytes = 0, topBytes = 0;
        QS_RETURN_IF_ERROR(r.u64(runs, "Num_Runs"));
        QS_RETURN_IF_ERROR(r.u8(offsetBytes, "Offset_Bytes"));
        QS_RETURN_IF_ERROR(r.u8(topBytes, "Top_Bytes"));
        for (int i = 0; i < 6; ++i) {
            uint8_t z = 0;
            QS_RETURN_IF_ERROR(r.u8(z, "Reserved"));
            if (z) return r.error("Reserved", "must be zero");
        }
        const Dims& d = desc.dims;
        const uint64_t columns = d.columns();
        if (runs < columns || runs > payload.size())
            return r.error("Num_Runs", std::to_string(runs) + " is not in [" + std::to_string(columns) + ", payload size]");
        Layout l = layoutFor(columns, runs, d.d, attrBytes(desc.type));
        if (offsetBytes != l.offsetBytes || topBytes != l.topBytes)
            return r.error("Offset_Bytes", "widths " + std::to_string(offsetBytes) + "/" + std::to_string(topBytes) +
                                               " are not the canonical " + std::to_string(l.offsetBytes) + "/" +
                                               std::to_string(l.topBytes) + " for these dims and runs");
        if (payload.size() != l.total)
            return {ErrorCode::kCorrupt, "SBR_ payload is " + std::to_string(payload.size()) + " bytes, expected " +
                                             std::to_string(l.total) + " for " + std::to_string(runs) + " runs"};
        const uint8_t* p = payload.data();
        uint64_t prev = loadWidth(p + l.offsets, l.offsetBytes);
        if (prev != 0) return {ErrorCode::kCorrupt, "SBR_ payload: Column_Offsets[0] is not 0"};
        for (uint64_t c = 0; c < columns; ++c) {
            const uint64_t next = loadWidth(p + l.offsets + (c + 1) * l.offsetBytes, l.offsetBytes);
            if (next <= prev || next > runs)
                return {ErrorCode::kCorrupt, "SBR_ payload: Column_Offsets[" + std::to_string(c + 1) + "] = " +
                                                 std::to_string(next) + " is not in (" + std::to_string(prev) + ", " +
                                                 std::to_string(runs) + "]"};
            uint64_t last = 0;
            for (uint64_t i = prev - c; i < next - c - 1; ++i) {
                const uint64_t top = loadWidth(p + l.tops + i * l.topBytes, l.topBytes);
                if (top <= last || top >= d.d)
                    return {ErrorCode::kCorrupt, "SBR_ payload: column " + std::to_string(c) + " has top " +
                                                     std::to_string(top) + " after " + std::to_string(last) +
                                                     " (tops must increase within (0, " + std::to_string(d.d) + "))"};
                last = top;
            }
            prev = next;
        }
        if (prev != runs) return {ErrorCode::kCorrupt, "SBR_ payload: Column_Offsets does not end at Num_Runs"};
        adopt(std::vector<uint8_t>(payload.begin(), payload.end()), l);
        return Status::ok();
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        withValueType(desc().type, [&](auto t) {
            using T = decltype(t);
            T* o = static_cast<T*>(out);
            const uint64_t bw = box.x1 - box.x0, bh = box.y1 - box.y0;
            parallelOverZ(box, options().threads, [&](uint32_t zLo, uint32_t zHi) {
                for (uint32_t y = box.y0; y < box.y1; ++y)
                    for (uint32_t x = box.x0; x < box.x1; ++x) {
                        const uint64_t c = uint64_t(y) * dims().w + x;
                        const uint64_t b = loadWidth(mOffsets + c * mL.offsetBytes, mL.offsetBytes);
                        const uint64_t e = loadWidth(mOffsets + (c + 1) * mL.offsetBytes, mL.offsetBytes);
                        T* col = o + (uint64_t(y - box.y0) * bw + (x - box.x0));
                        uint32_t z = zLo;
                        for (uint64_t r = firstRunAbove(c, b, e, zLo); r < e && z < zHi; ++r) {
                            const uint32_t top = r + 1 < e ? topOf(c, r) : dims().d;
                            const T value = T(loadWidth(mAttrs + r * mL.attrBytes, mL.attrBytes));
                            for (const uint32_t end = std::min(top, zHi); z < end; ++z) col[uint64_t(z - box.z0) * bw * bh] = value;
                        }
                    }
            });
        });
        return Status::ok();
    }

private:
    struct Layout {
        uint32_t offsetBytes = 4, topBytes = 2, attrBytes = 1;
        uint64_t offsets = 16, attrs = 0, tops = 0, total = 0;
    };
    using SampleFn = uint32_t (*)(const SbrRepresentation&, uint64_t column, uint32_t z);

    static Layout layoutFor(uint64_t columns, uint64_t runs, uint32_t d, size_t attrBytes) {
        Layout l;
        l.offsetBytes = runs <= UINT32_MAX ? 4 : 8;
        l.topBytes = d <= 0xFFFF ? 2 : 4;
        l.attrBytes = uint32_t(attrBytes);
        l.attrs = align8(l.offsets + (columns + 1) * l.offsetBytes);
        l.tops = align8(l.attrs + runs * l.attrBytes);
        l.total = align8(l.tops + (runs - columns) * l.topBytes);
        return l;
    }
    static uint64_t loadWidth(const uint8_t* p, uint32_t bytes) {
        switch (bytes) {
            case 1: return *p;
            case 2: return loadLe<uint16_t>(p);
            case 4: return loadLe<uint32_t>(p);
            default: return loadLe<uint64_t>(p);
        }
    }
    static void storeWidth(uint8_t* p, uint64_t v, uint32_t bytes) { std::memcpy(p, &v, bytes); }

    // Point query for one combination of widths: a binary search for the first stored
    // top above z (none: the column's last run).
    template <typename O, typename Tp, typename A>
    static uint32_t sampleImpl(const SbrRepresentation& s, uint64_t c, uint32_t z) {
        const uint64_t b = loadLe<O>(s.mOffsets + c * sizeof(O));
        const uint64_t e = loadLe<O>(s.mOffsets + (c + 1) * sizeof(O));
        const uint8_t* tops = s.mTops + (b - c) * sizeof(Tp);
        uint64_t lo = 0, len = e - b - 1;
        while (len > 0) {
            const uint64_t half = len >> 1;
            const bool below = loadLe<Tp>(tops + (lo + half) * sizeof(Tp)) <= z;
            lo = below ? lo + half + 1 : lo;
            len = below ? len - half - 1 : half;
        }
        return loadLe<A>(s.mAttrs + (b + lo) * sizeof(A));
    }
    template <typename O, typename Tp>
    static SampleFn pickAttr(uint32_t attrBytes) {
        return attrBytes == 1 ? &sampleImpl<O, Tp, uint8_t>
             : attrBytes == 2 ? &sampleImpl<O, Tp, uint16_t>
                              : &sampleImpl<O, Tp, uint32_t>;
    }
    static SampleFn pick(const Layout& l) {
        if (l.offsetBytes == 4)
            return l.topBytes == 2 ? pickAttr<uint32_t, uint16_t>(l.attrBytes) : pickAttr<uint32_t, uint32_t>(l.attrBytes);
        return l.topBytes == 2 ? pickAttr<uint64_t, uint16_t>(l.attrBytes) : pickAttr<uint64_t, uint32_t>(l.attrBytes);
    }

    uint32_t topOf(uint64_t c, uint64_t r) const { return uint32_t(loadWidth(mTops + (r - c) * mL.topBytes, mL.topBytes)); }
    // First run of column c (runs [b, e)) whose top is above z.
    uint64_t firstRunAbove(uint64_t c, uint64_t b, uint64_t e, uint32_t z) const {
        uint64_t lo = b, hi = e - 1;
        while (lo < hi) {
            const uint64_t mid = lo + (hi - lo) / 2;
            if (topOf(c, mid) <= z)
                lo = mid + 1;
            else
                hi = mid;
        }
        return lo;
    }

    void adopt(std::vector<uint8_t> payload, const Layout& l) {
        mPayload = std::move(payload);
        mL = l;
        mOffsets = mPayload.data() + l.offsets;
        mAttrs = mPayload.data() + l.attrs;
        mTops = mPayload.data() + l.tops;
        mSample = pick(l);
    }

    Layout mL;
    const uint8_t* mOffsets = nullptr;
    const uint8_t* mAttrs = nullptr;
    const uint8_t* mTops = nullptr;
    SampleFn mSample = nullptr;
};

}  // namespace

std::unique_ptr<Representation> makeSbrRepresentation(const RepresentationOptions& options) {
    return std::make_unique<SbrRepresentation>(options);
}

}  // namespace qs::convert::detail
