// .vdb in and out: files written by OpenVDB's API read through qs::convert::openVdb and
// round-tripped through .qs; files we write read back with OpenVDB's API.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "qs/convert/representation.h"
#include "qs/convert/vdb.h"
#include "qs/io.h"
#include "test_support.h"
#include "vdb_fixtures.h"

namespace qs::convert {
namespace {

class Vdb : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        sDir = ::testing::TempDir() + "/vdb_fixtures";
        std::filesystem::create_directories(sDir);
        test::writeVdbFixtures(sDir);
    }
    static std::string path(const std::string& name) { return sDir + "/" + name; }

    // Reads a grid with our reader; fails the test on error.
    static Volume read(const std::string& file, const VdbReadOptions& o, VdbVolumeInfo* info = nullptr) {
        auto src = openVdb(path(file), o, info);
        EXPECT_TRUE(src) << src.status().toString();
        if (!src) return {};
        auto v = readAll(**src);
        EXPECT_TRUE(v) << v.status().toString();
        return v ? std::move(*v) : Volume{};
    }
    static Status openError(const std::string& file, const VdbReadOptions& o) {
        auto src = openVdb(path(file), o);
        return src ? Status::ok() : src.status();
    }
    static inline std::string sDir;
};

TEST_F(Vdb, ListsGrids) {
    auto grids = listVdbGrids(path("grids.vdb"));
    ASSERT_TRUE(grids) << grids.status().toString();
    ASSERT_EQ(grids->size(), 3u);
    EXPECT_EQ((*grids)[0].name, "density");
    EXPECT_TRUE((*grids)[0].floating);
    EXPECT_EQ((*grids)[1].name, "strata");
    EXPECT_TRUE((*grids)[1].integer);
    EXPECT_EQ((*grids)[1].valueType, "int32");
    EXPECT_EQ((*grids)[2].valueType, "vec3s");
}

TEST_F(Vdb, ApiWrittenIntGridRoundTripsThroughQs) {
    VdbVolumeInfo info;
    const Volume v = read("grids.vdb", {}, &info);  // the first integer grid, after a float grid
    ASSERT_EQ(info.grid, "strata");
    // Expected values: OpenVDB's own getValue over the active bounding box.
    const auto probe = test::dumpVdb(path("grids.vdb"), "strata", {0, 0, 0}, {1, 1, 1});
    const std::array<int32_t, 3> o = probe.bboxMin;
    EXPECT_EQ(info.origin, o);
    const Dims dims{uint32_t(probe.bboxMax[0] - o[0] + 1), uint32_t(probe.bboxMax[1] - o[1] + 1),
                    uint32_t(probe.bboxMax[2] - o[2] + 1)};
    ASSERT_EQ(v.dims(), dims);
    EXPECT_EQ(v.type(), AttrType::kU8);
    const auto want = test::dumpVdb(path("grids.vdb"), "strata", o, dims);
    uint64_t nonBackgroundInactive = 0;
    for (uint64_t i = 0; i < dims.voxels(); ++i) {
        ASSERT_EQ(double(v.view().at(i)), want.values[i]) << "voxel " << i;
        nonBackgroundInactive += !want.active[i] && want.values[i] != 0;
    }
    EXPECT_EQ(nonBackgroundInactive, 2u) << "the fixture's inactive non-background voxels are inside the extent";

    // Through .qs and back, bit-exact.
    auto q = buildQuadStack(v.view());
    ASSERT_TRUE(q) << q.status().toString();
    auto bytes = serialize(*q);
    ASSERT_TRUE(bytes);
    auto back = readMemory(*bytes);
    ASSERT_TRUE(back) << back.status().toString();
    auto decoded = back->decode();
    ASSERT_TRUE(decoded);
    EXPECT_FALSE(firstDifference(v.view(), decoded->view()));

    // And out to .vdb again: OpenVDB reads the same values, every non-zero voxel active.
    const std::string out = sDir + "/strata_out.vdb";
    VdbWriteInfo wi;
    ASSERT_TRUE(writeVdb(out, decoded->view(), {"strata_copy", {1, 1, 1}}, &wi));
    const auto ours = test::dumpVdb(out, "strata_copy", {0, 0, 0}, dims);
    EXPECT_EQ(ours.valueType, "int32");
    uint64_t nonZero = 0;
    for (uint64_t i = 0; i < dims.voxels(); ++i) {
        ASSERT_EQ(ours.values[i], want.values[i]) << "voxel " << i;
        ASSERT_EQ(ours.active[i], want.values[i] != 0 ? 1 : 0) << "voxel " << i;
        nonZero += want.values[i] != 0;
    }
    EXPECT_EQ(ours.activeVoxels, nonZero);
    EXPECT_EQ(wi.activeVoxels, nonZero);
    EXPECT_EQ(wi.fileBytes, std::filesystem::file_size(out));
}

TEST_F(Vdb, InactiveVoxelsMapToAStatedValue) {
    VdbReadOptions o;
    o.inactiveValue = 1;
    VdbVolumeInfo info;
    const Volume v = read("grids.vdb", o, &info);
    const auto want = test::dumpVdb(path("grids.vdb"), "strata", info.origin, v.dims());
    for (uint64_t i = 0; i < v.dims().voxels(); ++i)
        ASSERT_EQ(double(v.view().at(i)), want.active[i] ? want.values[i] : 1.0) << "voxel " << i;
    o.inactiveValue = 256;  // does not fit u8
    EXPECT_EQ(openError("grids.vdb", o).code(), ErrorCode::kInvalidArgument);
}

TEST_F(Vdb, FloatGridsNeedQuantization) {
    const Status s = openError("floats.vdb", {});
    EXPECT_EQ(s.code(), ErrorCode::kUnsupported);
    EXPECT_NE(s.message().find("'density'"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("quantiz"), std::string::npos) << s.message();

    VdbReadOptions o;
    o.quantize = VdbQuantize{false, 0.0, 1.0};
    o.type = AttrType::kU8;
    VdbVolumeInfo info;
    const Volume v = read("floats.vdb", o, &info);
    const auto want = test::dumpVdb(path("floats.vdb"), "", info.origin, v.dims());
    for (uint64_t i = 0; i < v.dims().voxels(); ++i)
        ASSERT_EQ(v.view().at(i), uint32_t(std::clamp(std::round(want.values[i] * 255.0), 0.0, 255.0))) << i;
    EXPECT_NE(info.mapping.find("round"), std::string::npos) << info.mapping;

    // From the grid's own range: its maximum maps to the type's maximum (u16 by default).
    o = {};
    o.quantize = VdbQuantize{};
    const Volume w = read("floats.vdb", o);
    EXPECT_EQ(w.type(), AttrType::kU16);
    uint32_t mx = 0;
    for (uint64_t i = 0; i < w.dims().voxels(); ++i) mx = std::max(mx, w.view().at(i));
    EXPECT_EQ(mx, 65535u);
}

TEST_F(Vdb, UnsupportedGridsAreNamed) {
    Status s = openError("vectors.vdb", {});
    EXPECT_EQ(s.code(), ErrorCode::kUnsupported);
    EXPECT_NE(s.message().find("'velocity'"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("vec3s"), std::string::npos) << s.message();

    VdbReadOptions o;
    o.grid = "nope";
    s = openError("grids.vdb", o);
    EXPECT_EQ(s.code(), ErrorCode::kNotFound);
    EXPECT_NE(s.message().find("'strata' (int32)"), std::string::npos) << s.message();

    s = openError("negative.vdb", {});
    EXPECT_EQ(s.code(), ErrorCode::kOutOfRange);
    EXPECT_NE(s.message().find("[-3, 4]"), std::string::npos) << s.message();
    o = {};
    o.quantize = VdbQuantize{};
    o.type = AttrType::kU8;
    const Volume v = read("negative.vdb", o);
    EXPECT_EQ(v.view().at(0), 0u);
    EXPECT_EQ(v.view().at(7), 255u);

    s = openError("empty.vdb", {});
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(s.message().find("no active voxels"), std::string::npos) << s.message();

    EXPECT_FALSE(openVdb(path("does-not-exist.vdb")));
}

TEST_F(Vdb, OurFilesRoundTripEveryType) {
    // u32 values above 2^31 are bit-cast into the Int32Grid and back; nodata becomes the
    // background and comes back as nodata.
    for (AttrType t : {AttrType::kU8, AttrType::kU16, AttrType::kU32}) {
        test::LayeredParams p;
        p.dims = {19, 14, 23};
        p.type = t;
        Volume v = test::makeLayered(p);
        if (t == AttrType::kU32) v.set(3, 4, 5, 0xFFFFFFF0u);
        v.setNodata(0);
        const std::string out = sDir + "/ours_" + std::string(attrTypeName(t)) + ".vdb";
        ASSERT_TRUE(writeVdb(out, v.view()));
        auto src = openVdb(out);
        ASSERT_TRUE(src) << src.status().toString();
        auto back = readAll(**src);
        ASSERT_TRUE(back);
        EXPECT_EQ(back->desc().nodata, std::optional<uint32_t>(0));
        EXPECT_EQ(back->type(), t);
        EXPECT_FALSE(firstDifference(v.view(), back->view())) << attrTypeName(t);
    }
}

TEST_F(Vdb, RepresentationReadsForeignInt32Grids) {
    // The openvdb representation opens an API-written file (first Int32Grid, offset origin).
    auto rep = readRepresentation(path("grids.vdb"));
    ASSERT_TRUE(rep) << rep.status().toString();
    VdbVolumeInfo info;
    const Volume v = read("grids.vdb", {}, &info);
    auto back = (*rep)->decode();
    ASSERT_TRUE(back);
    EXPECT_FALSE(firstDifference(v.view(), back->view()));
    const Dims& d = v.dims();
    EXPECT_EQ((*rep)->sampleUnchecked(d.w - 1, d.h / 2, 0), v.at(d.w - 1, d.h / 2, 0));
}

}  // namespace
}  // namespace qs::convert
