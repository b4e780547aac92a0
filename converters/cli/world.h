// qs — world-coordinate helpers shared by sample, borehole and the GIS commands.
#pragma once

#include <array>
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

}  // namespace qs::cli
