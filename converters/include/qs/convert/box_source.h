// qs/convert — inputs that deliver any box of their voxels, in any order of calls: the
// tiled build (`qs convert --tile`) reads one tile at a time from them, so that no dense
// copy of the whole volume is made. NetCDF variables (hyperslabs) and OpenVDB grids
// (accessor reads) are such inputs.
#pragma once

#include <array>
#include <cstdint>

#include "qs/source.h"
#include "qs/status.h"

namespace qs::convert {

class BoxSource : public SlabSource {
public:
    // Writes the box [lo, lo + n) (x, y, z in voxels) to out, x fastest, then y, then z.
    // kOutOfRange when the box leaves the volume. Not to be called from two threads at once.
    virtual Status readBox(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& n, void* out) = 0;
};

}  // namespace qs::convert
