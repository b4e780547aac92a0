// QuadStack converters — the common file header of the baseline representations
// (dense, sbr, octree, gigavoxels, block444, zstd, xz). QuadStack writes .qs files and OpenVDB
// writes .vdb files; every other baseline writes this header followed by its payload,
// which is its in-memory layout verbatim (documented in each baseline's header).
//
// Version 1.0. All fields little-endian.
//
//   | Header   | Payload            |
//   | 64 bytes | Payload_Size bytes |
//
//   offset size  field
//   0      8     Magic_Number       89 51 53 42 4C 0D 0A 1A  ("\x89QSBL\r\n\x1a")
//   8      2     Version_Major      1; a reader rejects a newer major
//   10     2     Version_Minor      0; a reader accepts any minor of its major
//   12     4     Kind               four ASCII characters: "DENS" "SBR_" "OCTR" "GVOX"
//                                   "B444" "ZSTD" "XZ__"
//   16     1     Attr_Type          bytes per value: 1, 2 or 4
//   17     1     Flags              bit 0: Nodata is present; bits 1..7 reserved (zero)
//   18     2     Reserved           zero
//   20     4     Width              voxels along x, >= 1
//   24     4     Height             voxels along y, >= 1
//   28     4     Depth              voxels along z, >= 1
//   32     4     Nodata             the nodata value (zero when absent)
//   36     4     Reserved           zero
//   40     8     Payload_Size       bytes after the header; the file ends there
//   48     8     Payload_Checksum   XXH64 (seed 0) of the payload
//   56     8     Reserved           zero
//
// A reader rejects: a wrong magic (kBadMagic), another Kind than the one it reads
// (kBadMagic), a newer major (kUnsupportedVersion), a file shorter or longer than
// 64 + Payload_Size (kTruncated / kCorrupt), non-zero reserved bits, an invalid type or
// zero dims (kCorrupt), a checksum mismatch (kChecksumMismatch).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "qs/convert/representation.h"
#include "qs/io.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs::convert::detail {

inline constexpr uint8_t kBaselineMagic[8] = {0x89, 'Q', 'S', 'B', 'L', 0x0D, 0x0A, 0x1A};
inline constexpr uint16_t kBaselineMajor = 1;
inline constexpr uint16_t kBaselineMinor = 0;
inline constexpr uint32_t kBaselineHeaderSize = 64;

// Kind tags: four ASCII characters read as a little-endian u32 (like .qs section ids;
// qs::sectionName prints them).
inline constexpr uint32_t kKindDense = sectionId("DENS");
inline constexpr uint32_t kKindSbr = sectionId("SBR_");
inline constexpr uint32_t kKindOctree = sectionId("OCTR");
inline constexpr uint32_t kKindBlock444 = sectionId("B444");
inline constexpr uint32_t kKindGigaVoxels = sectionId("GVOX");
inline constexpr uint32_t kKindZstd = sectionId("ZSTD");
inline constexpr uint32_t kKindXz = sectionId("XZ__");

// Header + payload, ready to be written.
std::vector<uint8_t> makeBaselineFile(uint32_t kind, const VolumeDesc& desc, std::span<const uint8_t> payload);

struct BaselineFile {
    uint32_t kind = 0;
    uint16_t minor = 0;
    VolumeDesc desc;
    std::span<const uint8_t> payload;  // points into the bytes given to parseBaselineFile
};

// Validates the header (and the checksum) of a baseline file of the expected kind.
Expected<BaselineFile> parseBaselineFile(std::span<const uint8_t> bytes, uint32_t expectedKind);

// The kind of a baseline file from its first 16 bytes, or 0 when the magic differs.
uint32_t peekBaselineKind(std::span<const uint8_t> head);

// A representation whose in-memory layout is one byte array, written verbatim as the
// payload of its baseline file: memory = payload, file = header + payload.
class PayloadRepresentation : public Representation {
public:
    uint64_t memoryBytes() const override { return mPayload.size(); }
    Expected<std::vector<uint8_t>> serialize() const override { return makeBaselineFile(mKind, desc(), mPayload); }

protected:
    PayloadRepresentation(std::string name, uint32_t kind, const RepresentationOptions& options)
        : Representation(std::move(name), options), mKind(kind) {}

    // Validates the payload of a file whose header describes `desc` and, when it is
    // valid, takes it (into mPayload); else leaves the content unchanged.
    virtual Status adoptPayload(std::span<const uint8_t> payload, const VolumeDesc& desc) = 0;

    Status doLoad(std::span<const uint8_t> bytes, VolumeDesc& desc) final {
        QS_ASSIGN_OR_RETURN(BaselineFile f, parseBaselineFile(bytes, mKind));
        QS_RETURN_IF_ERROR(adoptPayload(f.payload, f.desc));
        desc = f.desc;
        return Status::ok();
    }

    std::vector<uint8_t> mPayload;

private:
    uint32_t mKind;
};

}  // namespace qs::convert::detail
