// qs — world-coordinate helpers shared by sample, borehole and the GIS commands.
#pragma once

#include <array>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli.h"

namespace qs::cli {

// The file's georeference, or a CliError saying there is none.
const Georeference& requireGeoref(const QuadStack& q);

// The geographic transform of the file's CRS, or a CliError naming why there is none.
GeoTransform requireGeoTransform(const QuadStack& q);

// Name of the unit of a value from the attribute table ("" when none).
std::string unitName(const QuadStack& q, uint32_t value);

// The attribute value named by `text`: a number, or a unit name from the attribute
// table (exact, else case-insensitive). A CliError lists the known names otherwise.
uint32_t resolveUnit(const QuadStack& q, const std::string& text);

// What `qs info` and `qs georef` report of a file's georeference, as JSON: the CRS
// ({epsg, name, wkt (through PROJ for an EPSG-only CRS), kind, backend} or null), the world
// extent ({x: [lo, hi], y, z, unit, vertical} of the volume's corners, null without a
// georeference) and the attribute table ([{value, name}]).
nlohmann::json crsJson(const QuadStack& q);
nlohmann::json extentJson(const QuadStack& q);
nlohmann::json unitsJson(const QuadStack& q);

// --exaggeration E|auto (qs render, qs view): qs::proportionsOf (qs/render.h) with "auto"
// or a positive number, else a CliError.
Proportions proportionsOf(const std::string& option, const std::optional<Georeference>& g, const Dims& d);

// The model's world extent for messages: "x [lo, hi], y [lo, hi], z [lo, hi] (UNIT)".
std::string extentText(const QuadStack& q);

// The voxel column (i, j) holding the world point (x, y) (CRS units), as `qs borehole`
// finds it; a CliError outside the footprint names the point, the column and the extent.
std::array<uint32_t, 2> worldColumn(const QuadStack& q, double x, double y);

// The voxels a world box covers: corners (X0, Y0, Z0) and (X1, Y1, Z1) in CRS units, in any
// order, mapped to voxel space (the box's eight corners, so a rotated map gives their
// bounding box), widened to whole voxels ([floor, ceil), within 1e-6 voxel of an integer
// counting as on it). A CliError naming `option`, the box and the extent when the box is
// empty or not inside the volume.
Box worldBoxToVoxels(const QuadStack& q, const std::array<double, 6>& corners, const std::string& option);

// Runs fn with std::cout captured (for --json, which prints one JSON document instead
// of the text fn prints); returns the captured text. cout is restored on every path out.
std::string captureStdout(const std::function<void()>& fn);

}  // namespace qs::cli
