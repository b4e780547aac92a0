// QuadStack — the CRS of a georeference as other formats write it (NetCDF grid
// mappings, xarray's spatial_ref), through PROJ. Part of the qsgeo library (qs/geo.h).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "qs/georef.h"
#include "qs/status.h"

namespace qs {

struct CrsExport {
    std::string wkt;    // the georeference's WKT verbatim, else PROJ's WKT1 (GDAL flavour) of its EPSG code
    std::string name;   // e.g. "Amersfoort / RD New"
    uint32_t epsg = 0;  // the georeference's code, else the EPSG id of its WKT; 0: none
    // The CF 1.8 grid mapping (Appendix F): grid_mapping_name ("" where CF has no name
    // for the projection: then only crs_wkt describes it) and its numeric and text
    // attributes (parameters in degrees and the CRS's units, the ellipsoid, the names).
    std::string cfGridMappingName;
    std::vector<std::pair<std::string, std::vector<double>>> cfNumbers;
    std::vector<std::pair<std::string, std::string>> cfText;
};

// kInvalidArgument when the georeference declares no CRS, kUnsupported for an EPSG code
// PROJ does not know, kParseError for malformed WKT.
Expected<CrsExport> exportCrs(const Georeference& g);

}  // namespace qs
