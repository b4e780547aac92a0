// Surface grids written as ESRI ASCII, GeoTIFF and OpenEXR and read back with GDAL and
// OpenEXR: size, placement, CRS, nodata and every value.
#include <gtest/gtest.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "qs/convert/grid.h"
#include "qs/qs.h"
#include "temp_files.h"
#include "test_support.h"

namespace qs {
namespace {

namespace fs = std::filesystem;

using test::tempPath;

struct ReadBack {
    uint32_t w = 0, h = 0;
    std::array<double, 6> gt{};
    std::vector<double> values;  // file rows, NaN where nodata
    bool rdNew = false;          // the CRS is EPSG:28992
    bool hasCrs = false;
};

ReadBack readWithGdal(const std::string& path) {
    GDALAllRegister();
    ReadBack r;
    GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
    EXPECT_NE(ds, nullptr) << path;
    if (!ds) return r;
    r.w = uint32_t(ds->GetRasterXSize());
    r.h = uint32_t(ds->GetRasterYSize());
    EXPECT_EQ(ds->GetGeoTransform(r.gt.data()), CE_None);
    if (const OGRSpatialReference* srs = ds->GetSpatialRef()) {
        r.hasCrs = true;
        OGRSpatialReference rd;
        rd.importFromEPSG(28992);
        r.rdNew = srs->IsSame(&rd);
    }
    GDALRasterBand* band = ds->GetRasterBand(1);
    int hasNodata = 0;
    const double nodata = band->GetNoDataValue(&hasNodata);
    EXPECT_TRUE(hasNodata);
    r.values.resize(size_t(r.w) * r.h);
    EXPECT_EQ(band->RasterIO(GF_Read, 0, 0, int(r.w), int(r.h), r.values.data(), int(r.w), int(r.h), GDT_Float64, 0, 0),
              CE_None);
    for (double& v : r.values)
        if (v == nodata) v = NAN;
    GDALClose(ds);
    return r;
}

ReadBack readWithOpenExr(const std::string& path) {
    ReadBack r;
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    r.w = uint32_t(dw.max.x - dw.min.x + 1);
    r.h = uint32_t(dw.max.y - dw.min.y + 1);
    const auto* gt = file.header().findTypedAttribute<Imf::M33dAttribute>("geotransform");
    EXPECT_NE(gt, nullptr);
    if (gt) {
        const Imath::M33d& m = gt->value();
        r.gt = {m[0][2], m[0][0], m[0][1], m[1][2], m[1][0], m[1][1]};
    }
    if (const auto* crs = file.header().findTypedAttribute<Imf::StringAttribute>("crs")) {
        r.hasCrs = true;
        r.rdNew = crs->value() == "EPSG:28992";
    }
    std::vector<float> z(size_t(r.w) * r.h);
    Imf::FrameBuffer fb;
    fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z.data()), sizeof(float), sizeof(float) * r.w));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    r.values.assign(z.begin(), z.end());
    return r;
}

struct GridCase {
    const char* name;
    const char* ext;
    bool georef;
};

class GridRoundTrip : public ::testing::TestWithParam<GridCase> {};

TEST_P(GridRoundTrip, ReadsBackWithCrsPlacementAndValues) {
    const GridCase& c = GetParam();
    test::LayeredParams lp;
    lp.dims = {23, 17, 30};
    lp.seed = 4;
    Volume v = test::makeLayered(lp);
    QuadStack q = buildQuadStack(v.view()).value();
    const Georeference g = [] {
        Georeference r = Georeference::fromOriginSpacing({120000, 480000, -12}, {100, 100, 0.5});
        r.epsg = 28992;
        return r;
    }();
    if (c.georef) q.setGeoref(g);
    const uint32_t value = v.view().at(5, 5, 0);
    const SurfaceGrid grid = c.georef ? layerSurfaceWorld(q, value, SurfaceSide::kTop).value()
                                      : layerSurface(q, value, SurfaceSide::kTop).value();
    const std::string path = tempPath(std::string(c.name) + c.ext);
    ASSERT_TRUE(convert::writeGrid(path, grid, c.georef ? &g : nullptr));
    const ReadBack r = std::string(c.ext) == ".exr" ? readWithOpenExr(path) : readWithGdal(path);
    ASSERT_EQ(r.w, grid.width);
    ASSERT_EQ(r.h, grid.height);
    // North-up: row 0 is the northern edge.
    const double dx = c.georef ? 100 : 1, x0 = c.georef ? 120000 : 0, y0 = c.georef ? 480000 : 0;
    EXPECT_DOUBLE_EQ(r.gt[0], x0);
    EXPECT_DOUBLE_EQ(r.gt[1], dx);
    EXPECT_DOUBLE_EQ(r.gt[2], 0);
    EXPECT_DOUBLE_EQ(r.gt[3], y0 + dx * grid.height);
    EXPECT_DOUBLE_EQ(r.gt[4], 0);
    EXPECT_DOUBLE_EQ(r.gt[5], -dx);
    EXPECT_EQ(r.hasCrs, c.georef);
    EXPECT_EQ(r.rdNew, c.georef);
    uint64_t present = 0;
    for (uint32_t row = 0; row < r.h; ++row)
        for (uint32_t i = 0; i < r.w; ++i) {
            const double want = grid.at(i, grid.height - 1 - row);
            const double got = r.values[size_t(row) * r.w + i];
            ASSERT_EQ(std::isnan(got), std::isnan(want)) << i << " " << row;
            if (std::isnan(want)) continue;
            ASSERT_EQ(float(got), float(want)) << i << " " << row;
            ++present;
        }
    EXPECT_GT(present, 0u);
    EXPECT_LT(present, uint64_t(grid.width) * grid.height);  // the test unit has holes
}

INSTANTIATE_TEST_SUITE_P(Formats, GridRoundTrip,
                         ::testing::Values(GridCase{"asc", ".asc", true}, GridCase{"tif", ".tif", true},
                                           GridCase{"exr", ".exr", true}, GridCase{"asc_voxel", ".asc", false},
                                           GridCase{"tif_voxel", ".tif", false}, GridCase{"exr_voxel", ".exr", false}),
                         [](const auto& info) { return std::string(info.param.name); });

SurfaceGrid smallGrid() {
    SurfaceGrid g;
    g.width = 4, g.height = 3;
    g.z = {1, 2, 3, 4, 5, NAN, 7, 8, 9, 10, 11, 12};
    return g;
}

TEST(Grid, RotatedGridsGoToGeoTiffOnly) {
    Georeference g = Georeference::fromOriginSpacing({1000, 2000, 0}, {10, 10, 1}, 30.0);
    g.epsg = 32631;
    const SurfaceGrid grid = smallGrid();
    const std::string asc = tempPath("rotated.asc");
    const Status s = convert::writeAsciiGrid(asc, grid, &g);
    EXPECT_EQ(s.code(), ErrorCode::kUnsupported);
    EXPECT_NE(s.message().find("rotated"), std::string::npos);
    EXPECT_FALSE(fs::exists(asc));
    const std::string tif = tempPath("rotated.tif");
    ASSERT_TRUE(convert::writeGeoTiff(tif, grid, &g));
    const ReadBack r = readWithGdal(tif);
    // The centre of file pixel (c, r) is the centre of column (c, h - 1 - r).
    for (uint32_t row = 0; row < r.h; ++row)
        for (uint32_t c = 0; c < r.w; ++c) {
            const double px = r.gt[0] + (c + 0.5) * r.gt[1] + (row + 0.5) * r.gt[2];
            const double py = r.gt[3] + (c + 0.5) * r.gt[4] + (row + 0.5) * r.gt[5];
            const Vec3 want = voxelToCrs(g, {c + 0.5, grid.height - 1 - row + 0.5, 0});
            EXPECT_NEAR(px, want[0], 1e-6);
            EXPECT_NEAR(py, want[1], 1e-6);
            const double z = grid.at(c, grid.height - 1 - row);
            const double got = r.values[size_t(row) * r.w + c];
            EXPECT_TRUE(std::isnan(z) ? std::isnan(got) : got == z);
        }
}

TEST(Grid, NodataCollisionAndUnknownFormatLeaveNoFile) {
    const SurfaceGrid grid = smallGrid();
    convert::GridWriteOptions o;
    o.nodata = 7;
    for (const char* ext : {".asc", ".tif"}) {
        const std::string path = tempPath(std::string("collide") + ext);
        EXPECT_EQ(convert::writeGrid(path, grid, nullptr, o).code(), ErrorCode::kInvalidArgument);
        EXPECT_FALSE(fs::exists(path));
    }
    EXPECT_EQ(convert::writeGrid(tempPath("x.png"), grid, nullptr).code(), ErrorCode::kInvalidArgument);
    // No temporary files are left behind in the folder.
    for (const auto& e : fs::directory_iterator(fs::path(tempPath("x")).parent_path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(Grid, AsciiGridText) {
    const SurfaceGrid grid = smallGrid();
    Georeference g = Georeference::fromOriginSpacing({500, 600, 0}, {2, 3, 1});
    const std::string path = tempPath("text.asc");
    ASSERT_TRUE(convert::writeAsciiGrid(path, grid, &g));
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    EXPECT_EQ(ss.str(),
              "ncols         4\nnrows         3\nxllcorner     500\nyllcorner     600\ndx            2\n"
              "dy            3\nNODATA_value  -9999\n9 10 11 12\n5 -9999 7 8\n1 2 3 4\n");
    EXPECT_FALSE(fs::exists(tempPath("text.prj")));  // no CRS, no .prj
}

}  // namespace
}  // namespace qs
