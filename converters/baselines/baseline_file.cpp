// The common baseline file header (baseline_file.h).
#include "baseline_file.h"

#include <cstring>

#include "qs/detail/bytes.h"
#include "qs/io.h"

namespace qs::convert::detail {

using qs::detail::ByteReader;

std::vector<uint8_t> makeBaselineFile(uint32_t kind, const VolumeDesc& desc, std::span<const uint8_t> payload) {
    // Fields at the offsets of the table in baseline_file.h; reserved bytes stay zero.
    std::vector<uint8_t> out(kBaselineHeaderSize + payload.size(), 0);
    uint8_t* h = out.data();
    auto put = [&](size_t offset, auto value) { std::memcpy(h + offset, &value, sizeof value); };
    std::memcpy(h, kBaselineMagic, 8);
    put(8, kBaselineMajor);
    put(10, kBaselineMinor);
    put(12, kind);
    put(16, uint8_t(attrBytes(desc.type)));
    put(17, uint8_t(desc.nodata ? 1 : 0));
    put(20, desc.dims.w);
    put(24, desc.dims.h);
    put(28, desc.dims.d);
    put(32, desc.nodata.value_or(0));
    put(40, uint64_t(payload.size()));
    put(48, checksum64(payload));
    if (!payload.empty()) std::memcpy(h + kBaselineHeaderSize, payload.data(), payload.size());
    return out;
}

uint32_t peekBaselineKind(std::span<const uint8_t> head) {
    if (head.size() < 16 || std::memcmp(head.data(), kBaselineMagic, 8) != 0) return 0;
    uint32_t kind;
    std::memcpy(&kind, head.data() + 12, 4);
    return kind;
}

Expected<BaselineFile> parseBaselineFile(std::span<const uint8_t> bytes, uint32_t expectedKind) {
    const std::string want = sectionName(expectedKind);
    if (bytes.size() < 8 || std::memcmp(bytes.data(), kBaselineMagic, 8) != 0)
        return Status(ErrorCode::kBadMagic, "not a QuadStack baseline file (magic bytes at offset 0 do not match)");
    ByteReader r(bytes.first(std::min<size_t>(bytes.size(), kBaselineHeaderSize)), "baseline header");
    uint8_t magic[8];
    for (auto& b : magic) QS_RETURN_IF_ERROR(r.u8(b, "Magic_Number"));
    BaselineFile f;
    uint16_t major = 0, reserved16 = 0;
    uint8_t type = 0, flags = 0;
    uint32_t nodata = 0, reserved32 = 0;
    uint64_t payloadSize = 0, checksum = 0, reserved64 = 0;
    QS_RETURN_IF_ERROR(r.u16(major, "Version_Major"));
    QS_RETURN_IF_ERROR(r.u16(f.minor, "Version_Minor"));
    QS_RETURN_IF_ERROR(r.u32(f.kind, "Kind"));
    if (f.kind != expectedKind)
        return Status(ErrorCode::kBadMagic, "baseline file of kind '" + sectionName(f.kind) + "', expected '" + want + "'");
    if (major > kBaselineMajor)
        return Status(ErrorCode::kUnsupportedVersion, "baseline file version " + std::to_string(major) + "." +
                                                          std::to_string(f.minor) + " is newer than this reader (" +
                                                          std::to_string(kBaselineMajor) + ".x)");
    QS_RETURN_IF_ERROR(r.u8(type, "Attr_Type"));
    QS_RETURN_IF_ERROR(r.u8(flags, "Flags"));
    QS_RETURN_IF_ERROR(r.u16(reserved16, "Reserved"));
    QS_RETURN_IF_ERROR(r.u32(f.desc.dims.w, "Width"));
    QS_RETURN_IF_ERROR(r.u32(f.desc.dims.h, "Height"));
    QS_RETURN_IF_ERROR(r.u32(f.desc.dims.d, "Depth"));
    QS_RETURN_IF_ERROR(r.u32(nodata, "Nodata"));
    QS_RETURN_IF_ERROR(r.u32(reserved32, "Reserved"));
    QS_RETURN_IF_ERROR(r.u64(payloadSize, "Payload_Size"));
    QS_RETURN_IF_ERROR(r.u64(checksum, "Payload_Checksum"));
    QS_RETURN_IF_ERROR(r.u64(reserved64, "Reserved"));
    auto corrupt = [&](const std::string& m) { return Status(ErrorCode::kCorrupt, want + " file: " + m); };
    if (type != 1 && type != 2 && type != 4)
        return corrupt("Attr_Type " + std::to_string(type) + " is not 1, 2 or 4");
    f.desc.type = AttrType(type);
    if (flags & ~1u) return corrupt("reserved bits of Flags are set (Flags = " + std::to_string(flags) + ")");
    if (reserved16 || reserved32 || reserved64) return corrupt("reserved header fields are not zero");
    if (flags & 1u) {
        if (nodata > attrMaxValue(f.desc.type))
            return corrupt("Nodata " + std::to_string(nodata) + " does not fit the attribute type");
        f.desc.nodata = nodata;
    } else if (nodata != 0) {
        return corrupt("Nodata is " + std::to_string(nodata) + " but the nodata flag is clear");
    }
    if (Status s = checkDims(f.desc.dims, f.desc.type); !s) return corrupt(s.message());
    const uint64_t available = bytes.size() - kBaselineHeaderSize;
    if (payloadSize > available)
        return Status(ErrorCode::kTruncated, want + " file: Payload_Size is " + std::to_string(payloadSize) +
                                                 " bytes but only " + std::to_string(available) + " follow the header");
    if (payloadSize < available)
        return corrupt(std::to_string(available - payloadSize) + " bytes follow the payload");
    f.payload = bytes.subspan(kBaselineHeaderSize, size_t(payloadSize));
    if (checksum64(f.payload) != checksum)
        return Status(ErrorCode::kChecksumMismatch, want + " file: payload checksum does not match");
    return f;
}

}  // namespace qs::convert::detail
