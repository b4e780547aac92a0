// .vdb test files written and read with OpenVDB's own API (no OpenVDB types here, so
// only vdb_fixtures.cpp compiles OpenVDB headers).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "qs/volume.h"

namespace qs::test {

// Writes into `dir`:
//   grids.vdb     "density" (float, first in the file), "strata" (int32: layers in the
//                 box (-5, 3, 10) + 23 × 17 × 19, an active tile, inactive voxels holding
//                 non-background values), "velocity" (vec3s)
//   vectors.vdb   "velocity" (vec3s) only
//   floats.vdb    "density" (float) only, values in [0, 1]
//   negative.vdb  "signed" (int32) with values in [-3, 4]
//   empty.vdb     "nothing" (int32) without active voxels
void writeVdbFixtures(const std::string& dir);

// A scalar grid read back with OpenVDB's API over the box [origin, origin + dims):
// values as double (grid.getValue) and active states, in x-fastest order.
struct VdbDump {
    std::string valueType;
    std::string name;
    double background = 0;
    uint64_t activeVoxels = 0;     // of the whole grid
    std::array<int32_t, 3> bboxMin{}, bboxMax{};  // active voxel bounding box (inclusive)
    std::vector<double> values;
    std::vector<uint8_t> active;
};
// Reads grid `grid` of `path` (empty: the first grid). Throws std::runtime_error on failure.
VdbDump dumpVdb(const std::string& path, const std::string& grid, std::array<int32_t, 3> origin, Dims dims);

}  // namespace qs::test
