// QuadStack — dense volumes.
//
// A volume is a dense grid w × h × d of attribute values, x fastest, then y, then z.
// z is the layering axis and points up (z = 0 is the bottom). All indices are 64-bit:
// volumes of 2^31 voxels and more are supported.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "qs/status.h"

namespace qs {

// Attribute storage type. The enumerator value is the size in bytes and is the value
// stored in the file header.
enum class AttrType : uint8_t { kU8 = 1, kU16 = 2, kU32 = 4 };

inline constexpr size_t attrBytes(AttrType t) { return static_cast<size_t>(t); }
inline constexpr uint64_t attrMaxValue(AttrType t) {
    return t == AttrType::kU8 ? 0xFFu : t == AttrType::kU16 ? 0xFFFFu : 0xFFFFFFFFu;
}
std::string_view attrTypeName(AttrType t);          // "u8", "u16", "u32"
Expected<AttrType> parseAttrType(std::string_view s);  // accepts u8|u16|u32 (and uint8...)

struct Dims {
    uint32_t w = 0;  // x extent (voxels)
    uint32_t h = 0;  // y extent (voxels)
    uint32_t d = 0;  // z extent (voxels), the layering axis

    uint64_t columns() const { return uint64_t(w) * h; }
    uint64_t voxels() const { return columns() * d; }
    bool operator==(const Dims&) const = default;
};

// Validates dims: none zero, and the byte size of a dense grid fits in 63 bits.
Status checkDims(const Dims& dims, AttrType type);

struct VolumeDesc {
    Dims dims;
    AttrType type = AttrType::kU8;
    std::optional<uint32_t> nodata;  // value meaning "no data" (kept as is, reported)
};

// Non-owning view over dense voxel data laid out x fastest, then y, then z.
class VolumeView {
public:
    VolumeView() = default;
    VolumeView(const void* data, VolumeDesc desc) : mData(static_cast<const uint8_t*>(data)), mDesc(desc) {}

    const VolumeDesc& desc() const { return mDesc; }
    const Dims& dims() const { return mDesc.dims; }
    AttrType type() const { return mDesc.type; }
    const uint8_t* data() const { return mData; }
    size_t byteSize() const { return size_t(mDesc.dims.voxels()) * attrBytes(mDesc.type); }

    uint64_t index(uint32_t x, uint32_t y, uint32_t z) const {
        return (uint64_t(z) * mDesc.dims.h + y) * mDesc.dims.w + x;
    }
    // Value at a linear index; no bounds check.
    uint32_t at(uint64_t i) const {
        switch (mDesc.type) {
            case AttrType::kU8: return mData[i];
            case AttrType::kU16: { uint16_t v; std::memcpy(&v, mData + 2 * i, 2); return v; }
            default: { uint32_t v; std::memcpy(&v, mData + 4 * i, 4); return v; }
        }
    }
    uint32_t at(uint32_t x, uint32_t y, uint32_t z) const { return at(index(x, y, z)); }

private:
    const uint8_t* mData = nullptr;
    VolumeDesc mDesc;
};

// Owning dense volume. Data is stored little-endian in the host's native integer
// representation (all supported hosts are little-endian; see format-spec).
class Volume {
public:
    Volume() = default;

    // Allocates a zero-filled volume; fails with kDimsOverflow / kOutOfMemory.
    static Expected<Volume> create(const VolumeDesc& desc);
    // Copies raw bytes (size must equal dims.voxels() * attrBytes(type)).
    static Expected<Volume> fromBytes(const VolumeDesc& desc, const void* data, size_t size);

    const VolumeDesc& desc() const { return mDesc; }
    const Dims& dims() const { return mDesc.dims; }
    AttrType type() const { return mDesc.type; }
    void setNodata(std::optional<uint32_t> nodata) { mDesc.nodata = nodata; }

    VolumeView view() const { return VolumeView(mBytes.data(), mDesc); }
    operator VolumeView() const { return view(); }  // NOLINT: a Volume is usable as a view

    uint8_t* data() { return mBytes.data(); }
    const uint8_t* data() const { return mBytes.data(); }
    size_t byteSize() const { return mBytes.size(); }

    uint32_t at(uint32_t x, uint32_t y, uint32_t z) const { return view().at(x, y, z); }
    void set(uint64_t i, uint32_t v) {
        switch (mDesc.type) {
            case AttrType::kU8: mBytes[i] = uint8_t(v); break;
            case AttrType::kU16: { uint16_t s = uint16_t(v); std::memcpy(&mBytes[2 * i], &s, 2); break; }
            default: std::memcpy(&mBytes[4 * i], &v, 4); break;
        }
    }
    void set(uint32_t x, uint32_t y, uint32_t z, uint32_t v) { set(view().index(x, y, z), v); }

    bool operator==(const Volume& o) const { return mDesc.dims == o.mDesc.dims && mDesc.type == o.mDesc.type && mBytes == o.mBytes; }

private:
    VolumeDesc mDesc;
    std::vector<uint8_t> mBytes;
};

// Index of the first voxel where a and b differ, or nullopt when equal (same dims
// and type required; a mismatch of those returns index 0).
std::optional<uint64_t> firstDifference(const VolumeView& a, const VolumeView& b);

}  // namespace qs
