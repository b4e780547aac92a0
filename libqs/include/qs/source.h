// QuadStack — volumes that arrive in z-slabs (files, generators, converters).
//
// A SlabSource delivers a volume bottom-up, a few complete xy planes at a time, so that
// the SBR (and from it the QuadStack) of a volume larger than memory can be built with
// memory proportional to the SBR, not to the volume.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "qs/sbr.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs {

class SlabSource {
public:
    virtual ~SlabSource() = default;
    virtual const VolumeDesc& desc() const = 0;
    // Writes planes [z0, z0 + nz) (nz · w · h values of desc().type, x fastest) to out.
    // Calls come in increasing z0 order, each starting where the last one ended.
    virtual Status read(uint32_t z0, uint32_t nz, void* out) = 0;
};

// A SlabSource over a volume already in memory.
class MemorySlabSource final : public SlabSource {
public:
    explicit MemorySlabSource(VolumeView v) : mView(v) {}
    const VolumeDesc& desc() const override { return mView.desc(); }
    Status read(uint32_t z0, uint32_t nz, void* out) override;

private:
    VolumeView mView;
};

// Number of planes per slab so that one slab is about `targetBytes`.
uint32_t slabPlanesFor(const VolumeDesc& desc, uint64_t targetBytes = uint64_t(64) << 20);

// Streams a source through the SBR builder, slab by slab.
Expected<Sbr> buildSbr(SlabSource& source, const SbrOptions& options = {},
                       uint64_t slabBytes = uint64_t(64) << 20);

// Reads a whole source into a dense volume.
Expected<Volume> readAll(SlabSource& source);

}  // namespace qs
