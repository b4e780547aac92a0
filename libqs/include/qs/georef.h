// QuadStack — georeference: how voxel indices map to a coordinate reference system.
//
// Optional content of a QuadStack (file section "georef"). The map is affine: the
// corner of voxel (i, j, k) (voxel index space, continuous) is at
//   [X, Y, Z, 1]^T = M · [i, j, k, 1]^T
// in the CRS, with M a row-major 4×4 matrix whose last row is (0, 0, 0, 1). The CRS is
// carried verbatim (EPSG code and/or WKT); GeographicLib-backed conversions live in
// qs/geo.h.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "qs/status.h"

namespace qs {

enum class VerticalAxis : uint8_t {
    kUp = 0,    // CRS Z is elevation, increasing with voxel k
    kDown = 1,  // CRS Z is depth, increasing downwards
};

struct Georeference {
    // Row-major voxel -> CRS affine transform; identity by default.
    std::array<double, 16> voxelToCrs{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    uint32_t epsg = 0;          // EPSG code of the horizontal (or compound) CRS; 0: none
    std::string wkt;            // WKT of the CRS, verbatim; may be empty
    VerticalAxis vertical = VerticalAxis::kUp;
    std::string verticalDatum;  // e.g. "NAP"; may be empty
    std::string linearUnit = "metre";

    bool operator==(const Georeference&) const = default;

    // M from an origin (CRS units: the corner of voxel (0, 0, 0)), a voxel spacing
    // (CRS units per voxel along i, j, k; positive) and a rotation of the i/j axes about
    // the vertical (degrees, counter-clockwise from the CRS X axis). With kUp,
    // Z = origin[2] + k · spacing[2]; with kDown the CRS Z is a depth (positive down),
    // Z = origin[2] − k · spacing[2], so origin[2] is the depth of the bottom face.
    static Georeference fromOriginSpacing(std::array<double, 3> origin, std::array<double, 3> spacing,
                                          double rotationDegrees = 0.0,
                                          VerticalAxis vertical = VerticalAxis::kUp);
};

// CRS units per voxel along i, j and k: the lengths of the columns of the affine map.
std::array<double, 3> voxelSpacing(const Georeference& g);

}  // namespace qs
