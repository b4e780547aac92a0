// QuadStack converters — VTK's XML formats: a volume as ImageData (.vti), a triangle mesh
// as PolyData (.vtp), read by ParaView, PyVista and every VTK program.
//
// Both are VTK XML files version 1.0, little endian, 64-bit headers (header_type UInt64),
// with every large array in one raw AppendedData block compressed by zlib in blocks of
// 1 MiB (compressor vtkZLibDataCompressor: a header of the block count, the block size,
// the size of a partial last block and every compressed size, then the zlib streams).
// Small arrays (field data) are inline ASCII.
//
// .vti: one cell per voxel (the extent 0..W × 0..H × 0..D of points), cells x fastest,
// then y, then z; origin, spacing and direction from the georeference (the corner of
// voxel (i, j, k) at voxelToCrs(i, j, k): origin its image of (0, 0, 0), spacing the
// lengths of the linear map's columns, direction their unit vectors), voxel units without
// one. One cell array per variable, named after it, of its voxel type (UInt8, UInt16,
// UInt32: the stored codes; a variable stored with a scale and offset keeps its codes and
// says so in field data). Where every variable is nodata a cell is hidden by VTK's
// ghost array (vtkGhostType = 32, HIDDENCELL), as QuadStack.to_pyvista() does. Field
// data: for one variable `nodata`, `unit_values`, `unit_names`, `unit_colors` (what
// to_pyvista() writes), for several each prefixed with the variable's name and `_`; then
// `<name>_scale_factor` / `<name>_add_offset` where not 1 / 0, `<name>_units` where given,
// `epsg` and `crs_wkt` (the georeference's WKT, else PROJ's for its EPSG code). The volume
// streams slab by slab from its sources, one ImageData Piece per z slab (VTK's readers
// assemble the pieces of a file into its whole extent): memory is a slab of every
// variable and its compressed blocks.
//
// .vtp: the points (Float64) and triangles (connectivity and offsets, Int64) of a mesh
// in world coordinates, point data `elevation` (or `depth`, the georeference's vertical
// axis) with each point's CRS Z, and field data `unit_value`, `unit_name`, `unit_color`
// (RGBA; the names QuadStack.to_pyvista() gives a unit's PolyData), `epsg`, `crs_wkt`.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "qs/attributes.h"
#include "qs/georef.h"
#include "qs/source.h"
#include "qs/status.h"
#include "qs/stream.h"

namespace qs::convert {

struct VtkVariable {
    SlabSource* source = nullptr;  // the voxels (its desc() gives the type and nodata)
    std::string name;              // the cell array's name ("" gives "values")
    AttributeTable attributes;     // unit names and colours
    std::string units;
    double scaleFactor = 1.0, addOffset = 0.0;  // value = code × scale + offset
};

struct VtkImageOptions {
    ProgressFn progress;  // voxels written of the volume's voxels (over all variables)
    int level = 6;        // zlib level 1..9
    unsigned threads = 0; // blocks compressed in parallel; 0: all cores
    uint32_t piecePlanes = 0;  // z planes per piece (the slab in memory); 0: about 64 MiB of all arrays
};

// Writes the variables (all on one grid) to `path` atomically. kInvalidArgument for no
// variable, variables of different dimensions or a georeference whose linear map has a
// zero-length column; kIoError when writing fails; a source's error as it is.
Status writeVtkImage(const std::string& path, const std::vector<VtkVariable>& variables,
                     const std::optional<Georeference>& georef, const VtkImageOptions& options = {});

struct VtkMesh {
    std::vector<std::array<double, 3>> points;       // world coordinates
    std::vector<std::array<uint32_t, 3>> triangles;  // indices into points
    std::optional<uint32_t> value;                   // field data `unit_value` (none: not written)
    std::string name;                                // field data `unit_name` ("": not written)
    std::array<uint8_t, 4> rgba{160, 160, 160, 255}; // field data `unit_color`
};

// Writes the mesh to `path` atomically; the point data is named after the georeference's
// vertical axis (`depth` when it points down, else `elevation`). kInvalidArgument for a
// triangle index outside the points; kIoError when writing fails.
Status writeVtkPolyData(const std::string& path, const VtkMesh& mesh, const Georeference* georef);

}  // namespace qs::convert
