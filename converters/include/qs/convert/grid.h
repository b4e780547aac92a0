// QuadStack converters — georeferenced 2D grids (layer surfaces, qs/surface.h) as ESRI
// ASCII grid, GeoTIFF (GDAL) and OpenEXR (single FLOAT channel).
//
// A grid holds one value per voxel column (i, j), row-major with i fastest, NaN where
// there is no value. Its placement comes from the georeference (columnGeotransform in
// qs/surface.h): the corner of column (i, j) is at gt applied to (i, j); without a
// georeference the grid is placed in voxel units (cell size 1, origin 0). Files are
// written north-up where the georeference allows it: when CRS Y grows with j (the usual
// case) rows are written from j = h - 1 down to 0 and the geotransform is adjusted.
// Every writer is atomic (temporary file in the target's folder, then rename).
#pragma once

#include <array>
#include <string>

#include "qs/georef.h"
#include "qs/status.h"
#include "qs/surface.h"

namespace qs::convert {

struct GridWriteOptions {
    double nodata = -9999.0;   // ASCII NODATA_value and GeoTIFF nodata (EXR uses NaN)
    std::string description;   // band description / EXR comment, e.g. "top of unit 2"
};

// How a grid is laid out in a file: the GDAL geotransform of the file's pixel (column c,
// row r) corners, and whether file row r holds grid row j = h - 1 - r (flipRows) or r.
struct GridPlacement {
    std::array<double, 6> geotransform{0, 1, 0, 0, 0, 1};
    bool flipRows = false;
};
// kUnsupported when the georeference tilts the vertical axis (see columnGeotransform).
Expected<GridPlacement> gridPlacement(const Georeference* georef, uint32_t height);

// ESRI ASCII grid (.asc): ncols, nrows, xllcorner, yllcorner, cellsize (dx and dy when
// the cells are not square), NODATA_value, then rows north to south. With a CRS a .prj
// file (ESRI WKT) is written beside it. kUnsupported for a rotated grid (the format has
// no rotation: write a GeoTIFF); kInvalidArgument when a value equals the nodata value.
Status writeAsciiGrid(const std::string& path, const SurfaceGrid& grid, const Georeference* georef,
                      const GridWriteOptions& options = {});

// GeoTIFF (.tif/.tiff), Float32, deflate-compressed, through GDAL's GTiff driver: the
// geotransform (carrying any rotation), the CRS from the EPSG code (else the WKT), the
// nodata value and the linear unit of the band.
Status writeGeoTiff(const std::string& path, const SurfaceGrid& grid, const Georeference* georef,
                    const GridWriteOptions& options = {});

// OpenEXR (.exr): one FLOAT channel "Z", NaN where absent, zip-compressed; attributes
// "geotransform" (M33d: rows (gt1 gt2 gt0), (gt4 gt5 gt3), (0 0 1)) and "crs"
// ("EPSG:n" or the WKT) when known.
Status writeExr(const std::string& path, const SurfaceGrid& grid, const Georeference* georef,
                const GridWriteOptions& options = {});

// The CRS of `georef` as a .prj file (ESRI WKT through GDAL, written atomically) beside
// `path`: its extension replaced by .prj. Returns the .prj's path, "" when the
// georeference declares no CRS (nothing written); kUnsupported for a CRS GDAL does not
// know. The ESRI ASCII grid and mesh writers use it.
Expected<std::string> writePrj(const std::string& path, const Georeference& georef);

// Chooses the writer by extension: .asc, .tif/.tiff or .exr (kInvalidArgument otherwise).
Status writeGrid(const std::string& path, const SurfaceGrid& grid, const Georeference* georef,
                 const GridWriteOptions& options = {});

}  // namespace qs::convert
