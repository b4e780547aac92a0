#include "qs/volume.h"

#include <new>
#include <string>

namespace qs {

std::string_view attrTypeName(AttrType t) {
    switch (t) {
        case AttrType::kU8: return "u8";
        case AttrType::kU16: return "u16";
        case AttrType::kU32: return "u32";
    }
    return "?";
}

Expected<AttrType> parseAttrType(std::string_view s) {
    if (s == "u8" || s == "uint8") return AttrType::kU8;
    if (s == "u16" || s == "uint16") return AttrType::kU16;
    if (s == "u32" || s == "uint32") return AttrType::kU32;
    return Status(ErrorCode::kInvalidArgument,
                  "unknown attribute type '" + std::string(s) + "' (expected u8, u16 or u32)");
}

Status checkDims(const Dims& dims, AttrType type) {
    if (dims.w == 0 || dims.h == 0 || dims.d == 0)
        return {ErrorCode::kInvalidArgument, "dimensions must be at least 1 (got " + std::to_string(dims.w) +
                                                 "x" + std::to_string(dims.h) + "x" + std::to_string(dims.d) + ")"};
    // w*h*d*bytes must fit in 63 bits: each factor < 2^32, so check stepwise.
    uint64_t bytes = uint64_t(dims.w) * dims.h;
    const bool overflow = __builtin_mul_overflow(bytes, uint64_t(dims.d) * attrBytes(type), &bytes);
    if (overflow || (bytes >> 63))
        return {ErrorCode::kDimsOverflow, "dimensions " + std::to_string(dims.w) + "x" + std::to_string(dims.h) +
                                              "x" + std::to_string(dims.d) + " overflow 63-bit byte sizes"};
    return Status::ok();
}

Expected<Volume> Volume::create(const VolumeDesc& desc) {
    QS_RETURN_IF_ERROR(checkDims(desc.dims, desc.type));
    Volume v;
    v.mDesc = desc;
    try {
        v.mBytes.assign(size_t(desc.dims.voxels()) * attrBytes(desc.type), 0);
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "cannot allocate a dense volume of " +
                                                   std::to_string(desc.dims.voxels() * attrBytes(desc.type)) + " bytes");
    }
    return v;
}

Expected<Volume> Volume::fromBytes(const VolumeDesc& desc, const void* data, size_t size) {
    QS_RETURN_IF_ERROR(checkDims(desc.dims, desc.type));
    const uint64_t expected = desc.dims.voxels() * attrBytes(desc.type);
    if (size != expected)
        return Status(ErrorCode::kInvalidArgument, "volume data is " + std::to_string(size) + " bytes, expected " +
                                                       std::to_string(expected));
    QS_ASSIGN_OR_RETURN(Volume v, create(desc));
    std::memcpy(v.mBytes.data(), data, size);
    return v;
}

std::optional<uint64_t> firstDifference(const VolumeView& a, const VolumeView& b) {
    if (!(a.dims() == b.dims()) || a.type() != b.type()) return uint64_t(0);
    const size_t n = a.byteSize();
    const size_t bytes = attrBytes(a.type());
    // Compare in large chunks, then locate the voxel.
    constexpr size_t kChunk = 1 << 16;
    for (size_t off = 0; off < n; off += kChunk) {
        const size_t len = std::min(kChunk, n - off);
        if (std::memcmp(a.data() + off, b.data() + off, len) != 0) {
            for (size_t i = off; i < off + len; ++i)
                if (a.data()[i] != b.data()[i]) return uint64_t(i / bytes);
        }
    }
    return std::nullopt;
}

}  // namespace qs
