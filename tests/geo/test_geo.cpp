// Georeferencing: file round trip, voxel <-> CRS, CRS <-> lon/lat against GeographicLib's
// own command-line tools (GeoConvert, CartConvert), boreholes, and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

// Runs a shell command and returns its standard output.
std::string run(const std::string& cmd) {
    std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
    if (!p) return "";
    std::string out;
    char buf[512];
    while (std::fgets(buf, sizeof buf, p.get())) out += buf;
    return out;
}

Georeference withEpsg(uint32_t epsg) {
    Georeference g = Georeference::fromOriginSpacing({0, 0, 0}, {1, 1, 1});
    g.epsg = epsg;
    return g;
}

TEST(Georef, EveryFieldRoundTripsThroughTheFile) {
    const Volume v = test::makeLayered({});
    QuadStack q = buildQuadStack(v.view()).value();
    Georeference g = Georeference::fromOriginSpacing({155000.5, 463000.25, -60}, {100, 100, 0.5}, 12.5,
                                                     VerticalAxis::kDown);
    g.epsg = 28992;
    g.wkt = "PROJCS[\"Amersfoort / RD New\"]";  // carried verbatim, even if not parsed here
    g.verticalDatum = "NAP";
    g.linearUnit = "metre";
    q.setGeoref(g);
    const std::string path = ::testing::TempDir() + "/georef.qs";
    ASSERT_TRUE(writeFile(q, path));
    auto r = readFile(path);
    ASSERT_TRUE(r) << r.status().toString();
    ASSERT_TRUE(r->georef());
    EXPECT_EQ(*r->georef(), g);
}

TEST(Georef, VoxelCrsRoundTripWithRotationAndDepth) {
    for (VerticalAxis axis : {VerticalAxis::kUp, VerticalAxis::kDown}) {
        const Georeference g = Georeference::fromOriginSpacing({1000, 2000, 50}, {25, 10, 0.5}, 30.0, axis);
        const Vec3 p{3.5, 7.25, 11.0};
        const Vec3 w = voxelToCrs(g, p);
        const Vec3 back = crsToVoxel(g, w).value();
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], p[i], 1e-9);
        // Rotated by 30 degrees: one voxel along i moves (25 cos 30, 25 sin 30).
        const Vec3 w1 = voxelToCrs(g, {4.5, 7.25, 11.0});
        EXPECT_NEAR(w1[0] - w[0], 25 * std::cos(M_PI / 6), 1e-9);
        EXPECT_NEAR(w1[1] - w[1], 25 * std::sin(M_PI / 6), 1e-9);
        EXPECT_NEAR(w[2], axis == VerticalAxis::kUp ? 50 + 5.5 : 50 - 5.5, 1e-12);
    }
}

TEST(Georef, PointsOutsideTheModel) {
    const Georeference g = Georeference::fromOriginSpacing({0, 0, 0}, {10, 10, 1});
    const Dims d{5, 4, 3};
    EXPECT_TRUE(crsToVoxelIndex(g, d, {49.9, 39.9, 2.9}));
    auto e = crsToVoxelIndex(g, d, {50.0, 1, 1});
    EXPECT_EQ(e.status().code(), ErrorCode::kOutOfRange);
    EXPECT_NE(e.status().message().find("outside the model"), std::string::npos);
    EXPECT_EQ(crsToVoxelIndex(g, d, {1, 1, -0.01}).status().code(), ErrorCode::kOutOfRange);
    Georeference singular = g;
    singular.voxelToCrs[0] = 0;
    singular.voxelToCrs[4] = 0;
    EXPECT_EQ(crsToVoxel(singular, {1, 1, 1}).status().code(), ErrorCode::kInvalidArgument);
}

struct UtmCase {
    uint32_t epsg;
    const char* zone;  // GeoConvert zone designation
    double lat, lon;
};

TEST(Georef, UtmUpsMatchGeoConvert) {
    const UtmCase cases[] = {
        {32631, "31n", 52.308, 4.738},    {32631, "31n", 52.0, 6.0},       // zone edge, kept in 31
        {32632, "32n", 52.0, 6.0},        {32632, "32n", 52.0, 5.999999},  // just west of the edge in 32
        {32734, "34s", -33.9, 18.4},      {32731, "31s", 0.5, 3.0},        // north of the equator, south CRS
        {32601, "1n", 10.0, -179.9},      {32660, "60n", 10.0, 179.9},     {32661, "n", 85.0, 10.0},
        {32761, "s", -87.0, -120.0},      {32633, "33n", 83.9, 15.0},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE("EPSG:" + std::to_string(c.epsg) + " at " + std::to_string(c.lat) + "," + std::to_string(c.lon));
        auto t = GeoTransform::create(withEpsg(c.epsg));
        ASSERT_TRUE(t) << t.status().toString();
        EXPECT_EQ(t->crs().backend, "GeographicLib");
        const Vec3 p = t->fromGeographic({c.lon, c.lat, 12}).value();
        char cmd[256];
        std::snprintf(cmd, sizeof cmd, "echo '%.10f %.10f' | GeoConvert -u -z %s -p 4", c.lat, c.lon, c.zone);
        std::istringstream out(run(cmd));
        std::string zone;
        double e = NAN, n = NAN;
        out >> zone >> e >> n;
        ASSERT_FALSE(std::isnan(e)) << "GeoConvert (Debian geographiclib-tools) gave no answer to: " << cmd;
        EXPECT_NEAR(p[0], e, 1e-3);
        EXPECT_NEAR(p[1], n, 1e-3);
        EXPECT_EQ(p[2], 12);
        // And back, compared with GeoConvert's inverse.
        const GeoPoint g = t->toGeographic(p).value();
        std::snprintf(cmd, sizeof cmd, "echo '%s %.4f %.4f' | GeoConvert -g -p 9", c.zone, p[0], p[1]);
        std::istringstream inv(run(cmd));
        double lat = NAN, lon = NAN;
        inv >> lat >> lon;
        EXPECT_NEAR(g.lat, lat, 1e-8);
        EXPECT_NEAR(g.lon, lon, 1e-8);
        EXPECT_NEAR(g.lat, c.lat, 1e-8);
    }
}

TEST(Georef, TransverseMercatorWktMatchesUtm) {
    // A WKT Transverse Mercator on WGS 84 with UTM 31N's parameters.
    Georeference g = Georeference::fromOriginSpacing({0, 0, 0}, {1, 1, 1});
    g.wkt =
        "PROJCS[\"WGS 84 / custom TM\",GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563]],"
        "PRIMEM[\"Greenwich\",0],UNIT[\"degree\",0.0174532925199433]],PROJECTION[\"Transverse_Mercator\"],"
        "PARAMETER[\"latitude_of_origin\",0],PARAMETER[\"central_meridian\",3],PARAMETER[\"scale_factor\",0.9996],"
        "PARAMETER[\"false_easting\",500000],PARAMETER[\"false_northing\",0],UNIT[\"metre\",1]]";
    auto t = GeoTransform::create(g);
    ASSERT_TRUE(t) << t.status().toString();
    EXPECT_EQ(t->crs().kind, CrsKind::kTransverseMercator);
    const Vec3 p = t->fromGeographic({4.738, 52.308, 0}).value();
    std::istringstream out(run("echo '52.308 4.738' | GeoConvert -u -z 31n -p 4"));
    std::string zone;
    double e, n;
    out >> zone >> e >> n;
    EXPECT_NEAR(p[0], e, 1e-3);
    EXPECT_NEAR(p[1], n, 1e-3);
    const GeoPoint back = t->toGeographic(p).value();
    EXPECT_NEAR(back.lat, 52.308, 1e-9);
    EXPECT_NEAR(back.lon, 4.738, 1e-9);
}

TEST(Georef, LocalEnuMatchesCartConvert) {
    Georeference g = Georeference::fromOriginSpacing({0, 0, 0}, {1, 1, 1});
    g.wkt =
        "PROJCRS[\"local ENU\",BASEGEOGCRS[\"WGS 84\",DATUM[\"World Geodetic System 1984\",ELLIPSOID[\"WGS 84\","
        "6378137,298.257223563]]],CONVERSION[\"topocentric\",METHOD[\"Geographic/topocentric conversions\",ID["
        "\"EPSG\",9837]],PARAMETER[\"Latitude of topocentric origin\",52,ANGLEUNIT[\"degree\",0.0174532925199433],"
        "ID[\"EPSG\",8834]],PARAMETER[\"Longitude of topocentric origin\",5,ANGLEUNIT[\"degree\",0.0174532925199433],"
        "ID[\"EPSG\",8835]],PARAMETER[\"Ellipsoidal height of topocentric origin\",10,LENGTHUNIT[\"metre\",1],ID["
        "\"EPSG\",8836]]],CS[Cartesian,3],AXIS[\"easting (X)\",east],AXIS[\"northing (Y)\",north],AXIS[\"ellipsoidal "
        "height (h)\",up],LENGTHUNIT[\"metre\",1]]";
    auto t = GeoTransform::create(g);
    ASSERT_TRUE(t) << t.status().toString();
    EXPECT_EQ(t->crs().kind, CrsKind::kLocalEnu);
    const Vec3 p = t->fromGeographic({5.01, 52.02, 35}).value();
    std::istringstream out(run("echo '52.02 5.01 35' | CartConvert -l 52 5 10 -p 6"));
    double x = NAN, y = NAN, z = NAN;
    out >> x >> y >> z;
    ASSERT_FALSE(std::isnan(x)) << "CartConvert (Debian geographiclib-tools) gave no answer";
    EXPECT_NEAR(p[0], x, 1e-5);
    EXPECT_NEAR(p[1], y, 1e-5);
    EXPECT_NEAR(p[2], z, 1e-5);
    const GeoPoint back = t->toGeographic(p).value();
    EXPECT_NEAR(back.height, 35, 1e-6);
}

TEST(Georef, RdNewThroughProj) {
    auto t = GeoTransform::create(withEpsg(28992));
    ASSERT_TRUE(t) << t.status().toString();
    EXPECT_EQ(t->crs().kind, CrsKind::kProj);
    // The Amersfoort tower, origin of RD (x 155000, y 463000), within PROJ's Helmert
    // fallback accuracy (Debian's proj-data has no RDNAPTRANS grid).
    const Vec3 p = t->fromGeographic({5.38720621, 52.15517440, 0}).value();
    EXPECT_NEAR(p[0], 155000, 3.0);
    EXPECT_NEAR(p[1], 463000, 3.0);
}

TEST(Georef, Errors) {
    Georeference bad = withEpsg(999999);
    EXPECT_EQ(GeoTransform::create(bad).status().code(), ErrorCode::kUnsupported);
    Georeference wkt = withEpsg(0);
    wkt.wkt = "PROJCS[\"broken\"";
    EXPECT_EQ(GeoTransform::create(wkt).status().code(), ErrorCode::kParseError);
    EXPECT_EQ(checkWkt("GEOGCS[").code(), ErrorCode::kParseError);
    EXPECT_EQ(GeoTransform::create(withEpsg(0)).status().code(), ErrorCode::kInvalidArgument);  // no CRS
    auto utm = GeoTransform::create(withEpsg(32631)).value();
    EXPECT_EQ(utm.fromGeographic({4, 95, 0}).status().code(), ErrorCode::kOutOfRange);
}

TEST(Georef, BoreholesEqualDenseColumns) {
    test::LayeredParams p;
    p.dims = {30, 25, 40};
    const Volume v = test::makeLayered(p);
    QuadStack q = buildQuadStack(v.view()).value();
    EXPECT_EQ(boreholeAt(q, 1, 1).status().code(), ErrorCode::kInvalidArgument);  // no georeference
    Georeference g = Georeference::fromOriginSpacing({120000, 480000, -20}, {100, 100, 0.5});
    g.epsg = 28992;
    q.setGeoref(g);
    for (uint32_t j = 0; j < p.dims.h; j += 3)
        for (uint32_t i = 0; i < p.dims.w; i += 2) {
            std::array<uint32_t, 2> col{};
            auto bh = boreholeAt(q, 120000 + 100.0 * i + 37, 480000 + 100.0 * j + 81, &col).value();
            EXPECT_EQ(col[0], i);
            EXPECT_EQ(col[1], j);
            // Top-down intervals, contiguous, covering the whole column; values = dense.
            double z = -20 + 0.5 * p.dims.d;
            for (const auto& iv : bh) {
                EXPECT_DOUBLE_EQ(iv.top, z);
                EXPECT_NEAR(iv.thickness, iv.top - iv.bottom, 1e-12);
                const uint32_t kTop = uint32_t(std::lround((iv.top + 20) / 0.5));
                const uint32_t kBottom = uint32_t(std::lround((iv.bottom + 20) / 0.5));
                for (uint32_t k = kBottom; k < kTop; ++k) ASSERT_EQ(v.at(i, j, k), iv.value);
                z = iv.bottom;
            }
            EXPECT_DOUBLE_EQ(z, -20);
        }
    EXPECT_EQ(boreholeAt(q, 119999, 480000).status().code(), ErrorCode::kOutOfRange);
}

}  // namespace
}  // namespace qs
