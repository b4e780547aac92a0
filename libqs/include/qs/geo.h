// QuadStack — world coordinates: voxel <-> CRS through the georeference, and CRS <->
// geographic (WGS84 longitude/latitude) through GeographicLib.
//
// Frames used in this header:
//   voxel: continuous voxel index space (i, j, k); voxel (i, j, k) is the unit cube whose
//          lower corner is (i, j, k); k grows upwards.
//   CRS:   the file's coordinate reference system (Georeference::epsg / wkt), in its own
//          units (metres for projected CRSs, degrees for geographic ones); Z is the
//          vertical coordinate as the file declares it (elevation or depth, in the
//          vertical datum named by Georeference::verticalDatum).
//   geographic: WGS84 longitude and latitude (degrees) and a height (metres). Heights are
//          passed through unchanged for projected CRSs (no vertical datum conversion);
//          for a local ENU CRS they are ellipsoidal heights.
//
// GeographicLib handles: EPSG:4326; WGS84 UTM zones 1–60 north (EPSG:32601–32660) and
// south (32701–32760); UPS north (32661) and south (32761); and any WKT CRS on the WGS84
// datum whose conversion is Transverse Mercator (EPSG method 9807) or geographic/
// topocentric (9837, a local east-north-up frame). Other CRSs (e.g. EPSG:28992, RD New,
// an oblique stereographic projection on the Bessel ellipsoid) are carried verbatim and
// coordinates in their own units always work; their lon/lat conversions go through PROJ
// (note: Debian's proj-data lacks the Dutch correction grids, so PROJ falls back to a
// Helmert transformation good to about a metre).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "qs/georef.h"
#include "qs/quadstack.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs {

using Vec3 = std::array<double, 3>;

struct GeoPoint {
    double lon = 0;     // longitude (degrees, WGS84, east positive)
    double lat = 0;     // latitude (degrees, WGS84, north positive)
    double height = 0;  // vertical coordinate (see the header comment)
};

enum class CrsKind : uint8_t {
    kNone,                // no CRS declared
    kGeographic,          // EPSG:4326: CRS X = longitude, Y = latitude (degrees)
    kUtmUps,              // WGS84 UTM or UPS (GeographicLib UTMUPS)
    kTransverseMercator,  // WGS84-based Transverse Mercator (GeographicLib TransverseMercator)
    kLocalEnu,            // WGS84 topocentric east-north-up (GeographicLib LocalCartesian)
    kProj,                // any other CRS PROJ understands (converted by PROJ)
};

struct CrsDescription {
    CrsKind kind = CrsKind::kNone;
    std::string name;        // e.g. "WGS 84 / UTM zone 31N"
    std::string backend;     // "GeographicLib", "PROJ" or "" (kNone)
    int zone = 0;            // UTM zone 1..60; 0 for UPS
    bool north = true;       // UTM/UPS hemisphere
    double a = 6378137.0;    // ellipsoid semi-major axis (metres)
    double f = 1 / 298.257223563;  // ellipsoid flattening
    double lat0 = 0, lon0 = 0;     // TM / ENU origin (degrees)
    double k0 = 1;                 // TM scale factor at the central meridian
    double falseEasting = 0, falseNorthing = 0;  // TM (metres)
    double h0 = 0;                 // ENU origin height above the ellipsoid (metres)
};

// Voxel -> CRS through the affine map.
Vec3 voxelToCrs(const Georeference& g, const Vec3& voxel);
// CRS -> voxel; kInvalidArgument when the map is singular or not affine.
Expected<Vec3> crsToVoxel(const Georeference& g, const Vec3& crs);

// The voxel (integer indices) containing a CRS point; kOutOfRange outside the volume,
// naming the point and the voxel it maps to.
Expected<std::array<uint32_t, 3>> crsToVoxelIndex(const Georeference& g, const Dims& dims, const Vec3& crs);

// Conversions between a georeference's CRS and WGS84 geographic coordinates. Create
// once per georeference and reuse (it holds the PROJ objects when PROJ is used).
class GeoTransform {
public:
    // Fails with kParseError for malformed WKT, kUnsupported for a CRS that neither
    // GeographicLib nor PROJ can convert, kInvalidArgument when no CRS is declared.
    static Expected<GeoTransform> create(const Georeference& g);
    GeoTransform(GeoTransform&&) noexcept;
    GeoTransform& operator=(GeoTransform&&) noexcept;
    ~GeoTransform();

    const CrsDescription& crs() const;
    // Geographic -> CRS (X, Y in the CRS's units; Z: the height as documented above).
    Expected<Vec3> fromGeographic(const GeoPoint& p) const;
    // CRS -> geographic.
    Expected<GeoPoint> toGeographic(const Vec3& crs) const;

private:
    GeoTransform();
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

// Interprets the CRS of a georeference without building a transform (cheap for
// EPSG-only georeferences; parses WKT with PROJ). kNone when nothing is declared.
Expected<CrsDescription> describeCrs(const Georeference& g);

// Checks a WKT string: kParseError naming PROJ's complaint when it is not a CRS.
Status checkWkt(const std::string& wkt);

// One run of a column in world units.
struct WorldInterval {
    uint32_t value = 0;
    double top = 0;        // CRS Z of the run's upper boundary (elevation, or depth if kDown)
    double bottom = 0;     // CRS Z of its lower boundary
    double thickness = 0;  // |top - bottom| (CRS vertical units)
};

// The column under CRS point (x, y) (a virtual borehole), top-down. kInvalidArgument
// without a georeference, kOutOfRange outside the model's footprint. `column` receives
// the voxel column's (i, j).
Expected<std::vector<WorldInterval>> boreholeAt(const QuadStack& q, double x, double y,
                                                std::array<uint32_t, 2>* column = nullptr);

}  // namespace qs
