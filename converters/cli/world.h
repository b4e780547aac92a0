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

// Runs fn with std::cout captured (for --json, which prints one JSON document instead
// of the text fn prints); returns the captured text. cout is restored on every path out.
std::string captureStdout(const std::function<void()>& fn);

}  // namespace qs::cli
