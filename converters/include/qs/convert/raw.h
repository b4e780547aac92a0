// QuadStack converters — raw volumes with a JSON sidecar.
//
// A raw volume is the dense grid as bytes (x fastest, then y, then z; little-endian
// u8/u16/u32) with a sidecar `NAME.raw.json` (or `NAME.json`) describing it:
//
//   { "dims": [w, h, d], "type": "u8" | "u16" | "u32", "nodata": 0 | null,
//     "voxel_size": [dx, dy, dz], "family": "...", "seed": 1,
//     "generator_version": "...",
//     "attributes": [ { "value": 1, "name": "sand", "color": [r, g, b, a] }, ... ] }
//
// Only dims and type are required.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "qs/attributes.h"
#include "qs/source.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs::convert {

struct RawSidecar {
    VolumeDesc desc;
    std::array<double, 3> voxelSize{1.0, 1.0, 1.0};  // metres (or the data's unit) per voxel
    std::string family;             // generator family, when generated
    std::optional<uint64_t> seed;   // generator seed, when generated
    std::string generatorVersion;   // when generated
    AttributeTable attributes;
};

// Path of the sidecar of a raw file: NAME.raw.json if it exists, else NAME.json if it
// exists, else NAME.raw.json (which then does not exist).
std::string sidecarPathFor(const std::string& rawPath);

Expected<RawSidecar> readSidecar(const std::string& jsonPath);
Expected<RawSidecar> parseSidecar(const std::string& json, const std::string& what);
std::string sidecarJson(const RawSidecar& sidecar);
Status writeSidecar(const std::string& jsonPath, const RawSidecar& sidecar);  // atomic

// Streams a raw file slab by slab (pread), checking its size against the description.
class RawFileSource final : public SlabSource {
public:
    static Expected<std::unique_ptr<RawFileSource>> open(const std::string& path, const VolumeDesc& desc);
    ~RawFileSource() override;
    const VolumeDesc& desc() const override { return mDesc; }
    Status read(uint32_t z0, uint32_t nz, void* out) override;

private:
    RawFileSource() = default;
    std::string mPath;
    VolumeDesc mDesc;
    int mFd = -1;
};

// Writes a dense volume as raw bytes, atomically.
Status writeRaw(const std::string& path, const VolumeView& volume);

// Called with every slab a streaming write has written: nz planes of the volume's type.
using SlabObserver = std::function<Status(const void* data, uint32_t nz)>;

// Streams a source to a raw file slab by slab (slabs of about slabBytes, see
// slabPlanesFor), so memory is one slab whatever the volume's size. Atomic like
// writeFileAtomic: the bytes go to a temporary file in the target's folder, which is
// fsync'ed and renamed over the target only when complete; on any error it is removed.
// `observer`, when set, sees each slab after it is written (e.g. to build an SBR in
// the same pass); an error it returns aborts the write.
Status writeRaw(const std::string& path, SlabSource& source, uint64_t slabBytes = uint64_t(64) << 20,
                const SlabObserver& observer = {});

}  // namespace qs::convert
