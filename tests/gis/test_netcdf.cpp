// NetCDF import of GeoTOP-like models (written here with the netCDF C API), export and
// round trip, and the errors for variables that are not voxel models.
#include <gtest/gtest.h>
#include <netcdf.h>
#include <sys/mount.h>
#include <unistd.h>


#include <cerrno>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "geotop_like.h"
#include "qs/convert/netcdf.h"
#include "qs/qs.h"
#include "temp_files.h"

namespace qs {
namespace {

namespace fs = std::filesystem;
using convert::NetcdfSource;

using test::tempPath;

struct NcCase {
    const char* name;
    test::GeotopParams params;
};

test::GeotopParams geotop(bool zyx, bool yDescending, bool depth, nc_type type, bool fill, bool nan = false) {
    test::GeotopParams p;
    p.zyx = zyx, p.yDescending = yDescending, p.depthAxis = depth, p.type = type, p.fill = fill, p.nanNodata = nan;
    return p;
}

class NetcdfImport : public ::testing::TestWithParam<NcCase> {};

// Every voxel, the nodata value, the georeference and the unit names.
void expectModel(const Volume& v, const NetcdfSource& src, const test::GeotopParams& p) {
    ASSERT_EQ(v.dims(), (Dims{p.nx, p.ny, p.nz}));
    const VolumeView view = v.view();
    const std::optional<uint32_t> nodata = src.desc().nodata;
    EXPECT_EQ(nodata.has_value(), p.fill);
    for (uint32_t k = 0; k < p.nz; ++k)
        for (uint32_t y = 0; y < p.ny; ++y)
            for (uint32_t x = 0; x < p.nx; ++x) {
                const int want = test::geotopLithok(x, y, k, p);
                if (want < 0)
                    ASSERT_EQ(view.at(x, y, k), *nodata) << x << " " << y << " " << k;
                else
                    ASSERT_EQ(view.at(x, y, k), uint32_t(want)) << x << " " << y << " " << k;
            }
    ASSERT_TRUE(src.georef().has_value());
    const Georeference& g = *src.georef();
    EXPECT_EQ(g.epsg, 28992u);
    EXPECT_EQ(g.linearUnit, "metre");
    const Georeference want = p.depthAxis
        ? Georeference::fromOriginSpacing({test::kGeotopX0, test::kGeotopY0, -test::kGeotopZ0},
                                          {test::kGeotopDx, test::kGeotopDy, test::kGeotopDz}, 0, VerticalAxis::kDown)
        : Georeference::fromOriginSpacing({test::kGeotopX0, test::kGeotopY0, test::kGeotopZ0},
                                          {test::kGeotopDx, test::kGeotopDy, test::kGeotopDz});
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(g.voxelToCrs[size_t(i)], want.voxelToCrs[size_t(i)], 1e-9) << i;
    EXPECT_EQ(g.vertical, want.vertical);
    const AttributeTable& t = src.attributes();
    ASSERT_EQ(t.size(), 5u);
    EXPECT_EQ(t.find(1)->name, "veen");
    EXPECT_EQ(t.find(6)->name, "matig_grof_zand");
}

TEST_P(NetcdfImport, VoxelsNodataGeoreferenceAndRoundTrip) {
    const test::GeotopParams& p = GetParam().params;
    const std::string in = tempPath(std::string(GetParam().name) + ".nc");
    ASSERT_EQ(test::writeGeotopLike(in, p), "");
    auto src = NetcdfSource::open(in, {"lithok"});
    ASSERT_TRUE(src) << src.status().message();
    EXPECT_EQ((*src)->desc().type, AttrType::kU8);
    Volume v = readAll(**src).value();
    expectModel(v, **src, p);

    // Through a QuadStack: lossless.
    QuadStack q = buildQuadStack(v.view()).value();
    Volume back = q.decode().value();
    ASSERT_EQ(std::memcmp(back.data(), v.data(), v.byteSize()), 0);

    // Export in the recorded layout, read it with the netCDF API, import it again.
    const std::string out = tempPath(std::string(GetParam().name) + "_back.nc");
    MemorySlabSource mem(back.view());
    convert::NetcdfWriteOptions wo;
    wo.layoutJson = (*src)->layoutJson();
    ASSERT_TRUE(convert::writeNetcdf(out, mem, (*src)->georef(), (*src)->attributes(), wo));
    int a = -1, b = -1;
    ASSERT_EQ(nc_open(in.c_str(), NC_NOWRITE, &a), NC_NOERR);
    ASSERT_EQ(nc_open(out.c_str(), NC_NOWRITE, &b), NC_NOERR);
    for (const char* name : {"lithok", p.dimNames[0], p.dimNames[1], p.dimNames[2]}) {
        int va, vb, na, nb, da[3], db[3];
        nc_type ta, tb;
        ASSERT_EQ(nc_inq_varid(a, name, &va), NC_NOERR);
        ASSERT_EQ(nc_inq_varid(b, name, &vb), NC_NOERR) << name;
        ASSERT_EQ(nc_inq_var(a, va, nullptr, &ta, &na, da, nullptr), NC_NOERR);
        ASSERT_EQ(nc_inq_var(b, vb, nullptr, &tb, &nb, db, nullptr), NC_NOERR);
        EXPECT_EQ(ta, tb) << name;
        ASSERT_EQ(na, nb) << name;
        size_t len = 1;
        for (int d = 0; d < na; ++d) {
            char an[NC_MAX_NAME + 1], bn[NC_MAX_NAME + 1];
            size_t la, lb;
            nc_inq_dim(a, da[d], an, &la);
            nc_inq_dim(b, db[d], bn, &lb);
            EXPECT_STREQ(an, bn) << name;
            EXPECT_EQ(la, lb) << name;
            len *= la;
        }
        std::vector<double> xa(len), xb(len);
        ASSERT_EQ(nc_get_var_double(a, va, xa.data()), NC_NOERR);
        ASSERT_EQ(nc_get_var_double(b, vb, xb.data()), NC_NOERR);
        for (size_t i = 0; i < len; ++i) {
            ASSERT_EQ(std::isnan(xa[i]), std::isnan(xb[i])) << name << " at " << i;
            if (std::isnan(xa[i])) continue;
            ASSERT_NEAR(xa[i], xb[i], 1e-9) << name << " at " << i;
        }
        if (std::string(name) == "lithok" && p.fill && !p.nanNodata) {
            double fa = 0, fb = 0;
            ASSERT_EQ(nc_get_att_double(a, va, "_FillValue", &fa), NC_NOERR);
            ASSERT_EQ(nc_get_att_double(b, vb, "_FillValue", &fb), NC_NOERR);
            EXPECT_EQ(fa, fb);
        }
    }
    int crs, epsg = 0;
    ASSERT_EQ(nc_inq_varid(b, "crs", &crs), NC_NOERR);
    EXPECT_EQ(nc_get_att_int(b, crs, "epsg_code", &epsg), NC_NOERR);
    EXPECT_EQ(epsg, 28992);
    nc_close(a);
    nc_close(b);
    auto again = NetcdfSource::open(out, {"lithok"});
    ASSERT_TRUE(again) << again.status().message();
    Volume v2 = readAll(**again).value();
    expectModel(v2, **again, p);
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, NetcdfImport,
    ::testing::Values(NcCase{"geotop", geotop(true, true, false, NC_FLOAT, true)},
                      NcCase{"xyz_order", geotop(false, true, false, NC_FLOAT, true)},
                      NcCase{"y_ascending", geotop(true, false, false, NC_DOUBLE, true)},
                      NcCase{"depth_axis", geotop(true, true, true, NC_FLOAT, true)},
                      NcCase{"ubyte_no_fill", geotop(true, true, false, NC_UBYTE, false)},
                      NcCase{"short_xyz_depth", geotop(false, false, true, NC_SHORT, true)},
                      NcCase{"nan_nodata", geotop(true, true, false, NC_FLOAT, true, true)}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Netcdf, StratNeedsSixteenBitsAndNamesItsType) {
    const std::string in = tempPath("strat.nc");
    test::GeotopParams p;
    ASSERT_EQ(test::writeGeotopLike(in, p), "");
    auto src = NetcdfSource::open(in, {"strat"});
    ASSERT_TRUE(src) << src.status().message();
    EXPECT_EQ((*src)->desc().type, AttrType::kU16);
    EXPECT_EQ((*src)->desc().nodata, std::optional<uint32_t>(0xFFFF));  // fill -127 is not a class value
    Volume v = readAll(**src).value();
    for (uint32_t k = 0; k < p.nz; ++k)
        for (uint32_t y = 0; y < p.ny; ++y)
            for (uint32_t x = 0; x < p.nx; ++x) {
                const int want = test::geotopStrat(x, y, k, p);
                ASSERT_EQ(v.view().at(x, y, k), want < 0 ? 0xFFFFu : uint32_t(want));
            }
    const auto layout = nlohmann::json::parse((*src)->layoutJson());
    EXPECT_EQ(layout["variable"], "strat");
    EXPECT_EQ(layout["type"], "float");
    EXPECT_EQ(layout["dimensions"], (std::vector<std::string>{"z", "y", "x"}));
}

TEST(Netcdf, WritesCfDefaultsWithoutALayout) {
    Volume v = Volume::create({{5, 4, 3}, AttrType::kU16, 9}).value();
    for (uint64_t i = 0; i < v.dims().voxels(); ++i) v.set(i, uint32_t(i % 7 == 0 ? 9 : 300 + i % 3));
    Georeference g = Georeference::fromOriginSpacing({10, 20, 30}, {2, 3, 4});
    g.epsg = 32631;
    AttributeTable t;
    t.set({300, "sand stone", {1, 2, 3, 255}, {}});
    const std::string out = tempPath("defaults.nc");
    MemorySlabSource mem(v.view());
    ASSERT_TRUE(convert::writeNetcdf(out, mem, g, t));
    auto src = NetcdfSource::open(out);  // the only 3D variable
    ASSERT_TRUE(src) << src.status().message();
    EXPECT_EQ((*src)->desc().type, AttrType::kU16);
    EXPECT_EQ((*src)->desc().nodata, std::optional<uint32_t>(9));
    Volume back = readAll(**src).value();
    ASSERT_EQ(std::memcmp(back.data(), v.data(), v.byteSize()), 0);
    EXPECT_EQ((*src)->georef()->epsg, 32631u);
    for (int i = 0; i < 16; ++i) EXPECT_NEAR((*src)->georef()->voxelToCrs[size_t(i)], g.voxelToCrs[size_t(i)], 1e-12);
    EXPECT_EQ((*src)->attributes().find(300)->name, "sand_stone");
    Georeference rotated = Georeference::fromOriginSpacing({0, 0, 0}, {1, 1, 1}, 30.0);
    EXPECT_EQ(convert::writeNetcdf(tempPath("rotated.nc"), mem, rotated, t).code(), ErrorCode::kUnsupported);
    EXPECT_FALSE(fs::exists(tempPath("rotated.nc")));
}

std::string ncText(int nc, int var, const char* name) {
    size_t len = 0;
    nc_type type = NC_NAT;
    if (nc_inq_att(nc, var, name, &type, &len) != NC_NOERR || type != NC_CHAR) return "<none>";
    std::string s(len, '\0');
    nc_get_att_text(nc, var, name, s.data());
    return s;
}

TEST(Netcdf, WritesTheCfGridMappingOfAnEpsgCode) {
    // An EPSG-only georeference (as Python writes it): the grid mapping gets CF's name and
    // parameters, the WKT (crs_wkt and spatial_ref) and an int epsg_code.
    Volume v = Volume::create({{4, 3, 2}, AttrType::kU8, 255}).value();
    for (uint64_t i = 0; i < v.dims().voxels(); ++i) v.set(i, uint32_t(i % 3));
    Georeference g = Georeference::fromOriginSpacing({120000, 480000, -10}, {100, 100, 0.5});
    g.epsg = 28992;
    const std::string out = tempPath("rdnew.nc");
    MemorySlabSource mem(v.view());
    ASSERT_TRUE(convert::writeNetcdf(out, mem, g, {}));
    int nc = -1, crs = -1, var = -1;
    ASSERT_EQ(nc_open(out.c_str(), NC_NOWRITE, &nc), NC_NOERR);
    ASSERT_EQ(nc_inq_varid(nc, "crs", &crs), NC_NOERR);
    ASSERT_EQ(nc_inq_varid(nc, "class", &var), NC_NOERR);
    EXPECT_EQ(ncText(nc, var, "grid_mapping"), "crs");
    EXPECT_EQ(ncText(nc, crs, "grid_mapping_name"), "oblique_stereographic");
    nc_type type = NC_NAT;
    ASSERT_EQ(nc_inq_atttype(nc, crs, "epsg_code", &type), NC_NOERR);
    EXPECT_EQ(type, NC_INT);
    int epsg = 0;
    nc_get_att_int(nc, crs, "epsg_code", &epsg);
    EXPECT_EQ(epsg, 28992);
    double fe = 0, lat0 = 0, invf = 0;
    nc_get_att_double(nc, crs, "false_easting", &fe);
    nc_get_att_double(nc, crs, "latitude_of_projection_origin", &lat0);
    nc_get_att_double(nc, crs, "inverse_flattening", &invf);
    EXPECT_DOUBLE_EQ(fe, 155000);
    EXPECT_NEAR(lat0, 52.1561605555556, 1e-9);
    EXPECT_NEAR(invf, 299.1528128, 1e-6);  // Bessel 1841
    const std::string wkt = ncText(nc, crs, "crs_wkt");
    EXPECT_NE(wkt.find("Amersfoort / RD New"), std::string::npos) << wkt;
    EXPECT_NE(wkt.find("AUTHORITY[\"EPSG\",\"28992\"]"), std::string::npos) << wkt;
    EXPECT_EQ(ncText(nc, crs, "spatial_ref"), wkt);
    EXPECT_EQ(ncText(nc, NC_GLOBAL, "Conventions"), "CF-1.8");
    nc_close(nc);
    // And it reads back as the same CRS.
    auto src = NetcdfSource::open(out);
    ASSERT_TRUE(src) << src.status().message();
    EXPECT_EQ((*src)->georef()->epsg, 28992u);
    EXPECT_EQ((*src)->georef()->wkt, wkt);
}

TEST(Netcdf, KeepsTheGlobalAttributesOfTheImport) {
    const std::string in = tempPath("globals.nc");
    test::GeotopParams p;
    ASSERT_EQ(test::writeGeotopLike(in, p), "");
    {
        int nc = -1;
        ASSERT_EQ(nc_open(in.c_str(), NC_WRITE, &nc), NC_NOERR);
        ASSERT_EQ(nc_redef(nc), NC_NOERR);
        for (const auto& [name, value] : std::vector<std::pair<const char*, std::string>>{
                 {"title", "GeoTOP v1.6 tile"}, {"Conventions", "CF-1.6"}, {"institution", "TNO"}, {"history", "made"}})
            ASSERT_EQ(nc_put_att_text(nc, NC_GLOBAL, name, value.size(), value.c_str()), NC_NOERR);
        const double version = 1.6;
        ASSERT_EQ(nc_put_att_double(nc, NC_GLOBAL, "model_version", NC_DOUBLE, 1, &version), NC_NOERR);
        ASSERT_EQ(nc_close(nc), NC_NOERR);
    }
    auto src = NetcdfSource::open(in, {"strat"});
    ASSERT_TRUE(src) << src.status().message();
    const auto layout = nlohmann::json::parse((*src)->layoutJson());
    EXPECT_EQ(layout["global_attributes"]["title"], "GeoTOP v1.6 tile");
    const std::string out = tempPath("globals-out.nc");
    convert::NetcdfWriteOptions o;
    o.layoutJson = (*src)->layoutJson();
    ASSERT_TRUE(convert::writeNetcdf(out, **src, (*src)->georef(), (*src)->attributes(), o));
    int nc = -1, crs = -1;
    ASSERT_EQ(nc_open(out.c_str(), NC_NOWRITE, &nc), NC_NOERR);
    EXPECT_EQ(ncText(nc, NC_GLOBAL, "title"), "GeoTOP v1.6 tile");
    EXPECT_EQ(ncText(nc, NC_GLOBAL, "Conventions"), "CF-1.6");  // the original's, not replaced
    EXPECT_EQ(ncText(nc, NC_GLOBAL, "institution"), "TNO");
    EXPECT_EQ(ncText(nc, NC_GLOBAL, "history"), "made");
    double version = 0;
    EXPECT_EQ(nc_get_att_double(nc, NC_GLOBAL, "model_version", &version), NC_NOERR);
    EXPECT_EQ(version, 1.6);
    // The original's grid mapping (a name without parameters) completed from PROJ.
    ASSERT_EQ(nc_inq_varid(nc, "crs", &crs), NC_NOERR);
    EXPECT_EQ(ncText(nc, crs, "grid_mapping_name"), "oblique_stereographic");
    double fn = 0;
    EXPECT_EQ(nc_get_att_double(nc, crs, "false_northing", &fn), NC_NOERR);
    EXPECT_DOUBLE_EQ(fn, 463000);
    EXPECT_NE(ncText(nc, crs, "spatial_ref").find("Amersfoort"), std::string::npos);
    nc_close(nc);
}

// A full disk: netcdf-c says only "NetCDF: HDF error"; the message names the output, the
// variable and the full disk, and the export leaves nothing behind. A 64 KiB tmpfs (root
// only) holds the definitions but not the 256 KiB of incompressible values.
TEST(Netcdf, FullDiskIsNamed) {
    if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a 64 KiB tmpfs";
    const fs::path dir = tempPath("full_disk");
    fs::create_directories(dir);
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=64k") != 0)
        GTEST_SKIP() << "cannot mount a tmpfs on " << dir << ": " << std::strerror(errno);
    struct Unmount {
        fs::path dir;
        ~Unmount() { ::umount2(dir.c_str(), MNT_DETACH); }
    } unmount{dir};
    Volume v = Volume::create({{64, 64, 64}, AttrType::kU8, std::nullopt}).value();
    uint64_t x = 88172645463325252ull;
    for (uint64_t i = 0; i < v.dims().voxels(); ++i) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;  // xorshift64: noise that deflate cannot shrink
        v.set(i, uint32_t(x >> 56));
    }
    const std::string out = (dir / "full.nc").string();
    MemorySlabSource mem(v.view());
    convert::NetcdfWriteOptions wo;
    wo.variable = "lithology";
    const Status st = convert::writeNetcdf(out, mem, std::nullopt, AttributeTable(), wo);
    ASSERT_FALSE(st);
    EXPECT_EQ(st.code(), ErrorCode::kIoError);
    const std::string& m = st.message();
    EXPECT_NE(m.find("variable 'lithology' of '" + out + "'"), std::string::npos) << m;
    EXPECT_NE(m.find("bytes free on its file system"), std::string::npos) << m;
    // ENOSPC when errno still holds it after the library's cleanup, else the free space.
    EXPECT_TRUE(m.find("No space left on device: the disk is full)") != std::string::npos ||
                m.find(": the disk may be full)") != std::string::npos)
        << m;
    EXPECT_TRUE(fs::is_empty(dir)) << "the export left files behind";
}

struct BadCase {
    const char* name;
    test::GeotopParams params;
    const char* variable;
    ErrorCode code;
    const char* message;
};

class NetcdfErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(NetcdfErrors, OneClearMessage) {
    const BadCase& c = GetParam();
    const std::string in = tempPath(std::string(c.name) + ".nc");
    ASSERT_EQ(test::writeGeotopLike(in, c.params), "");
    auto src = NetcdfSource::open(in, {c.variable});
    ASSERT_FALSE(src);
    EXPECT_EQ(src.status().code(), c.code);
    EXPECT_NE(src.status().message().find(c.message), std::string::npos) << src.status().message();
    EXPECT_EQ(src.status().message().find('\n'), std::string::npos);
}

test::GeotopParams withDims(std::array<const char*, 3> names) {
    test::GeotopParams p;
    p.dimNames = names;
    return p;
}
test::GeotopParams nonUniform() {
    test::GeotopParams p;
    p.nonUniformX = true;
    return p;
}
test::GeotopParams nonIntegral() {
    test::GeotopParams p;
    p.nonIntegral = true;
    return p;
}

INSTANTIATE_TEST_SUITE_P(
    Bad, NetcdfErrors,
    ::testing::Values(
        BadCase{"missing", {}, "lithoklasse", ErrorCode::kNotFound,
                "variable 'lithoklasse' not found in"},
        BadCase{"not3d", {}, "mask", ErrorCode::kInvalidArgument, "variable 'mask' has 2 dimensions (y, x); expected 3"},
        BadCase{"ambiguous", {}, "", ErrorCode::kInvalidArgument, "has 2 3D variables (lithok, strat)"},
        BadCase{"unknown_axes", withDims({"a", "b", "c"}), "lithok", ErrorCode::kInvalidArgument,
                "cannot tell the axis order of variable 'lithok' (c, b, a): dimension 'c' is not x, y or z"},
        BadCase{"non_uniform", nonUniform(), "lithok", ErrorCode::kInvalidArgument,
                "coordinate variable 'x' of variable 'lithok' is not uniformly spaced"},
        BadCase{"non_integral", nonIntegral(), "lithok", ErrorCode::kInvalidArgument,
                "variable 'lithok' holds the non-integral value 2.5 at (z="}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace qs
