// QuadStack converters — CF-style NetCDF voxel models (e.g. GeoTOP) in and out, through
// the netCDF C library.
//
// Import: one 3D variable of class values (integers, or floats holding integers) whose
// dimensions are the x, y and z axes in any order, e.g. (z, y, x) as in GeoTOP or
// (x, y, z). An axis is recognised by its coordinate variable's `axis` attribute, else
// its `standard_name` (projection_x/y_coordinate, longitude, latitude, height, depth,
// altitude, ...), else a `positive` attribute (z), else the dimension's name (x, y, z,
// lon, lat, depth, ...). Coordinate values are cell centres and must be uniformly
// spaced; they give the georeference: origin = corner of the first cell, spacing =
// |step|. Axes may run in either direction: voxels are reordered so that x and y grow
// with the CRS and z points up (for z `positive = "down"` the georeference is a depth
// axis). The CRS comes from the variable named by `grid_mapping` (else a variable "crs"):
// `epsg_code` (a number or "EPSG:n") and `spatial_ref` / `crs_wkt` (kept verbatim).
// `_FillValue` (else `missing_value`, else the netCDF default fill for non-byte types)
// and NaN become nodata; `scale_factor` / `add_offset` are applied; every other value
// must be a non-negative integer. The attribute type (u8/u16/u32) is the smallest that
// holds the values and the nodata value (the fill value when it is a non-negative
// integer, else the type's maximum). `flag_values` / `flag_meanings` become the
// attribute table.
//
// Export writes NetCDF-4: the variable with its coordinate variables (cell centres),
// CF attributes, a `crs` grid-mapping variable and `_FillValue`. The grid mapping is
// CF's (qs::exportCrs, through PROJ): grid_mapping_name and its parameters where CF
// names the projection, crs_wkt and spatial_ref (the same WKT; GDAL reads the latter)
// and epsg_code as an int. Given the layout recorded at import (NetcdfLayout::json, kept
// in the .qs metadata) it writes the same variable name, type, dimension names and
// order, axis directions, fill value and global attributes (title, institution,
// history...) back; Conventions is "CF-1.8" when the original named none.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "qs/attributes.h"
#include "qs/convert/box_source.h"
#include "qs/georef.h"
#include "qs/source.h"
#include "qs/status.h"
#include "qs/stream.h"

namespace qs::convert {

// A NetCDF file of B bytes may declare at most kNetcdfBaseVoxels + B x maxVoxelsPerByte
// values (deflate gives at most about 1000 bytes per compressed byte): declared
// dimensions are checked against the file's size before anything is allocated or read.
inline constexpr uint64_t kNetcdfBaseVoxels = uint64_t(1) << 24;
struct NetcdfImportOptions {
    std::string variable;  // the variable to read; empty: the only 3D variable
    uint64_t maxVoxelsPerByte = 4096;
    // A scalar field (floats such as probabilities): stored as codes on a grid of step
    // 2 × tolerance from the smallest value, code = round((v − min) / step), so that every
    // decoded value code × step + min is within `tolerance` of v (NetcdfSource::
    // quantization gives step and min; nodata stays nodata). Without it, only values
    // that are non-negative integers are accepted.
    std::optional<double> tolerance;
};

// A NetCDF variable delivered as z-slabs (two passes over the file: open() scans the
// values to choose the type and nodata and to check them; read() converts).
class NetcdfSource final : public BoxSource {
public:
    // kNotFound: no such variable; kInvalidArgument: not 3D, axes not recognised,
    // non-uniform coordinates, values that are not non-negative integers; kIoError:
    // the file cannot be read. Messages name the variable and its dimensions.
    static Expected<std::unique_ptr<NetcdfSource>> open(const std::string& path,
                                                        const NetcdfImportOptions& options = {});
    ~NetcdfSource() override;

    const VolumeDesc& desc() const override;
    Status read(uint32_t z0, uint32_t nz, void* out) override;
    Status readBox(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& n, void* out) override;

    const std::optional<Georeference>& georef() const;  // none without coordinate variables
    const AttributeTable& attributes() const;           // from flag_values / flag_meanings
    // The layout of the variable in the file as JSON (variable, dimensions, axis
    // directions, type, fill value, attributes), for writeNetcdf.
    const std::string& layoutJson() const;
    // Things the import decided that the user may want to know (one line each).
    const std::vector<std::string>& notes() const;
    // With NetcdfImportOptions::tolerance: (step, origin), a code v standing for
    // v × step + origin (VARS Scale_Factor and Add_Offset); else (1, 0).
    std::pair<double, double> quantization() const;

private:
    NetcdfSource();
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

// The 3D variables of a NetCDF file, in the file's order, with their dimensions: what a
// multi-variable import chooses from (every variable on one grid goes into one .qs).
struct NetcdfVariableShape {
    std::string name;
    std::array<std::string, 3> dimensions;
    std::array<uint64_t, 3> lengths{};
};
Expected<std::vector<NetcdfVariableShape>> listNetcdfVariables(const std::string& path);

struct NetcdfWriteOptions {
    std::string layoutJson;   // NetcdfSource::layoutJson of the original; empty: CF defaults
    std::string variable = "class";  // variable name without a layout
    int deflateLevel = 4;     // 0..9
    // Chunks of the variable: this many voxels along z (and at most 256 along x and y);
    // the data are written a chunk row of planes at a time through netcdf-c's chunk
    // cache, sized to hold them.
    uint32_t chunkPlanes = 16;
    ProgressFn progress;      // voxels written of the volume's voxels
};

// Writes `source` as a NetCDF-4 file at `path` (atomically). Without a layout: variable
// `options.variable` of the attribute type (ubyte/ushort/uint), dimensions (z, y, x)
// ascending, _FillValue = the nodata value; chunked (see chunkPlanes) and streamed slab
// by slab from the source. kUnsupported when the georeference is
// rotated or tilted (CF coordinate variables cannot express it).
Status writeNetcdf(const std::string& path, SlabSource& source, const std::optional<Georeference>& georef,
                   const AttributeTable& attributes, const NetcdfWriteOptions& options = {});

// Several variables on one grid into one file: the dimensions, coordinates, grid mapping
// and global attributes from the first variable's layout, then each variable as
// writeNetcdf writes one (its layout's name, type, fill value, packing and attributes).
// Every source must have the first one's dimensions (kInvalidArgument otherwise).
struct NetcdfVariableOut {
    SlabSource* source = nullptr;
    AttributeTable attributes;
    std::string layoutJson;  // as NetcdfWriteOptions::layoutJson, for this variable
    std::string name;        // the variable's name without a layout
    std::string units;       // written as `units` when not empty and the layout has none
};
Status writeNetcdfVariables(const std::string& path, const std::vector<NetcdfVariableOut>& variables,
                            const std::optional<Georeference>& georef, const NetcdfWriteOptions& options = {});

}  // namespace qs::convert
