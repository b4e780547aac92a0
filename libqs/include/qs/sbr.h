// QuadStack — the Stack-Based Representation (SBR), paper §4 (Graciano et al. 2018).
//
// Every column (x, y) of a volume is run-length encoded bottom-up as runs
// (attribute, top): `top` is the exclusive voxel height of the run's top, so the runs
// of a column have strictly increasing tops ending at d, and adjacent runs differ in
// attribute. The SBR is both the first step of the QuadStack build and a baseline.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "qs/status.h"
#include "qs/volume.h"

namespace qs {

struct SbrOptions {
    unsigned threads = 0;  // 0: hardware concurrency
};

class Sbr {
public:
    Sbr() = default;

    const Dims& dims() const { return mDesc.dims; }
    const VolumeDesc& desc() const { return mDesc; }
    AttrType type() const { return mDesc.type; }

    uint64_t columnIndex(uint32_t x, uint32_t y) const { return uint64_t(y) * mDesc.dims.w + x; }
    // Runs of column c (= y * w + x), bottom-up.
    std::span<const uint32_t> attrs(uint64_t c) const {
        return {mAttr.data() + mColStart[c], size_t(mColStart[c + 1] - mColStart[c])};
    }
    std::span<const uint32_t> tops(uint64_t c) const {
        return {mTop.data() + mColStart[c], size_t(mColStart[c + 1] - mColStart[c])};
    }
    uint32_t runCount(uint64_t c) const { return uint32_t(mColStart[c + 1] - mColStart[c]); }
    uint64_t totalRuns() const { return mAttr.size(); }
    uint32_t maxRuns() const;

    // Value of voxel (x, y, z) by binary search over the column's tops; no bounds check.
    uint32_t sample(uint32_t x, uint32_t y, uint32_t z) const;

    // Size of the SBR as stored compactly: a column offset table (4 or 8 bytes per
    // column plus one) and per run the attribute (attrBytes) and the top (2 or 4 bytes).
    uint64_t compactBytes() const;
    // Size of the in-memory arrays held by this object.
    uint64_t memoryBytes() const;

    // Writes the dense volume back (bit-exact).
    Expected<Volume> decode() const;

    // Raw arrays (column start offsets has columns()+1 entries).
    const std::vector<uint64_t>& columnStarts() const { return mColStart; }
    const std::vector<uint32_t>& attrArray() const { return mAttr; }
    const std::vector<uint32_t>& topArray() const { return mTop; }

private:
    friend class SbrBuilder;
    friend Expected<Sbr> buildSbr(const VolumeView& volume, const SbrOptions& options);
    VolumeDesc mDesc;
    std::vector<uint64_t> mColStart;
    std::vector<uint32_t> mAttr;
    std::vector<uint32_t> mTop;
};

// Streaming SBR builder: feed the volume as consecutive z-slabs (each slab holds nz
// complete xy planes, x fastest), bottom to top. Peak memory is about 20 bytes per run,
// independent of the volume size. Work is parallel over blocks of rows.
class SbrBuilder {
public:
    explicit SbrBuilder(const VolumeDesc& desc, SbrOptions options = {});
    ~SbrBuilder();
    SbrBuilder(const SbrBuilder&) = delete;
    SbrBuilder& operator=(const SbrBuilder&) = delete;

    // `data` holds nz planes (nz * w * h values of the volume's type). Fails when more
    // than d planes are fed in total.
    Status addSlab(const void* data, uint32_t nz);
    // All d planes must have been fed.
    Expected<Sbr> finish();

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

// Builds the SBR of a whole volume in memory (two passes, no intermediate buffers).
Expected<Sbr> buildSbr(const VolumeView& volume, const SbrOptions& options = {});

}  // namespace qs
