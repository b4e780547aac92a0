// QuadStack converters — OpenVDB .vdb files in and out (OpenVDB 10, Debian libopenvdb-dev).
//
// Writing: a volume becomes one Int32Grid (the grid type OpenVDB users keep labels in),
// index space = voxel indices (voxel (0, 0, 0) at coordinate (0, 0, 0)), transform =
// the voxel size. The background is the volume's nodata value when it has one, else 0:
// voxels equal to the background are inactive, every other voxel is active, and constant
// regions are pruned to tiles. u32 values above 2^31 − 1 are stored bit-cast (two's
// complement). The grid carries metadata that make the round trip exact:
//   qs_type (string "u8" | "u16" | "u32"), qs_extent_min / qs_extent_max (vec3i, the
//   inclusive voxel box of the volume), qs_nodata (int32, when the volume has nodata).
// Files use OpenVDB's default compression (Blosc where built in, plus active-mask
// compression), the size a VDB user gets.
//
// Reading: one scalar grid of a .vdb file as a volume.
// * Grid: the one named by `grid`, else the first integer grid (int32, int64) in file
//   order, else the first grid of any type (which then needs `quantize` if it is a float
//   grid). Vector, bool, string and point grids are rejected, naming the grid and its type.
// * Extent: qs_extent_min/max when present, else the bounding box of the active voxels
//   and tiles (evalActiveVoxelBoundingBox). Its minimum corner becomes voxel (0, 0, 0).
// * Values: every voxel of the extent takes the value OpenVDB stores for it, active or
//   not (inactive voxels outside any node hold the grid's background); `inactiveValue`
//   maps every inactive voxel to one stated value instead.
//   - integer grids: the values must lie within the attribute type, which is qs_type when
//     present, else `type`, else the smallest of u8/u16/u32 holding the grid's minimum
//     and maximum (active values, inactive tile values and the background); a qs_type of
//     u32 undoes the bit cast of negative int32 values.
//   - float and double grids, and integer grids with `quantize`: v = round((x − lo) /
//     (hi − lo) · M) clamped to [0, M], M the maximum of the type (`type`, default u16);
//     lo/hi given, or the grid's minimum and maximum. hi == lo maps everything to 0.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "qs/source.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs::convert {

// One grid of a .vdb file.
struct VdbGridInfo {
    std::string name;
    std::string valueType;   // OpenVDB's value type name: "int32", "float", "vec3s", ...
    bool integer = false;    // int32 / int64
    bool floating = false;   // float / double
    uint64_t activeVoxels = 0;
};

// The grids of a .vdb file in file order.
Expected<std::vector<VdbGridInfo>> listVdbGrids(const std::string& path);

struct VdbQuantize {
    bool fromGrid = true;       // lo, hi = the grid's minimum and maximum
    double lo = 0.0, hi = 1.0;  // used when fromGrid is false
};

struct VdbReadOptions {
    std::string grid;                         // empty: the first integer grid
    std::optional<AttrType> type;             // attribute type (see the header comment)
    std::optional<VdbQuantize> quantize;      // required for float grids
    std::optional<uint32_t> inactiveValue;    // every inactive voxel takes this value
};

// What was read, for reports.
struct VdbVolumeInfo {
    std::string grid, valueType;
    VolumeDesc desc;
    std::array<int32_t, 3> origin{0, 0, 0};   // index coordinate of voxel (0, 0, 0)
    std::array<double, 3> voxelSize{1.0, 1.0, 1.0};  // world units per voxel (transform scale)
    std::string mapping;                      // the value mapping in words
};

// Opens one grid of a .vdb file as a volume delivered in z-slabs (see the header
// comment for the choice of grid, extent and values). Errors: kIoError (unreadable,
// not a VDB), kNotFound (no grid of that name; the message lists the grids),
// kUnsupported (a non-scalar grid; a float grid without quantize), kOutOfRange (integer
// values outside the attribute type), kInvalidArgument (an empty extent).
Expected<std::unique_ptr<SlabSource>> openVdb(const std::string& path, const VdbReadOptions& options = {},
                                              VdbVolumeInfo* info = nullptr);

struct VdbWriteOptions {
    std::string gridName = "attribute";
    std::array<double, 3> voxelSize{1.0, 1.0, 1.0};  // world units per voxel
};

// What writeVdb wrote.
struct VdbWriteInfo {
    uint64_t activeVoxels = 0;  // voxels not equal to the background (active voxels and tiles)
    int32_t background = 0;
    uint64_t memoryBytes = 0;   // Grid::memUsage()
    uint64_t fileBytes = 0;
};

// Writes a volume as a .vdb file with one Int32Grid, atomically (qs::writeFileAtomic).
Status writeVdb(const std::string& path, const VolumeView& volume, const VdbWriteOptions& options = {},
                VdbWriteInfo* info = nullptr);

}  // namespace qs::convert
