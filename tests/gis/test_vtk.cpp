// VTK XML output (qs/convert/vtk.h) read back by an independent reader of the format:
// the XML head's pieces, extents and offsets, then every appended array's compression
// header and zlib blocks, decompressed and compared byte for byte with the volume.
// (python/tests/test_pyvista.py reads the same files with VTK's own readers.)
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>

#include "qs/convert/vtk.h"
#include "qs/qs.h"
#include "temp_files.h"
#include "test_support.h"

namespace qs {
namespace {

using test::tempPath;

Volume layered(Dims dims, uint64_t seed) {
    test::LayeredParams p;
    p.dims = dims;
    p.seed = seed;
    return test::makeLayered(p);
}

std::string readAll(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), {}};
}

// The appended arrays of a file, in the order of their offsets in the head, decompressed.
struct Parsed {
    std::string head;
    std::vector<std::vector<uint8_t>> arrays;
};

Parsed parse(const std::string& file) {
    Parsed p;
    const size_t open = file.find("<AppendedData encoding=\"raw\">");
    EXPECT_NE(open, std::string::npos);
    p.head = file.substr(0, open);
    const size_t base = file.find('_', open) + 1;
    const std::regex offsetRe("offset=\"([0-9]+)\"");
    for (std::sregex_iterator it(p.head.begin(), p.head.end(), offsetRe), end; it != end; ++it) {
        size_t at = base + size_t(std::stoull((*it)[1]));
        auto u64 = [&](size_t i) {
            uint64_t v = 0;
            std::memcpy(&v, file.data() + at + 8 * i, 8);
            return v;
        };
        const uint64_t blocks = u64(0), blockSize = u64(1), last = u64(2);
        EXPECT_EQ(blockSize, uint64_t(1) << 20);
        std::vector<uint8_t> out;
        size_t data = at + 8 * (3 + blocks);
        for (uint64_t b = 0; b < blocks; ++b) {
            const uint64_t packed = u64(3 + b);
            const uint64_t size = (b + 1 == blocks && last) ? last : blockSize;
            std::vector<uint8_t> raw(size);
            uLongf n = uLongf(size);
            EXPECT_EQ(uncompress(raw.data(), &n, reinterpret_cast<const Bytef*>(file.data() + data), uLong(packed)),
                      Z_OK);
            EXPECT_EQ(n, size);
            out.insert(out.end(), raw.begin(), raw.end());
            data += packed;
        }
        p.arrays.push_back(std::move(out));
    }
    EXPECT_NE(file.find("</AppendedData>\n</VTKFile>\n"), std::string::npos);
    return p;
}

TEST(VtkImage, PiecesHoldEveryVariableAndTheGhostArray) {
    // Two variables on one grid (u8 with nodata 0, u16 without), three pieces of 7 planes.
    const Volume a = layered({23, 17, 20}, 3);
    Volume b = Volume::create({{23, 17, 20}, AttrType::kU16, std::nullopt}).value();
    for (uint64_t i = 0; i < b.desc().dims.voxels(); ++i) {
        const uint16_t v = uint16_t(i * 2654435761u >> 7);
        std::memcpy(b.data() + 2 * i, &v, 2);
    }
    Volume an = a;
    an.setNodata(0);
    MemorySlabSource sa(an.view()), sb(b.view());
    const std::string path = tempPath("two.vti");
    Georeference g;
    g.voxelToCrs = {0, -2, 0, 1000, 3, 0, 0, 2000, 0, 0, 0.5, -10, 0, 0, 0, 1};  // axes swapped: a rotation
    g.epsg = 28992;
    convert::VtkImageOptions o;
    o.piecePlanes = 7;
    ASSERT_TRUE(convert::writeVtkImage(path, {{&sa, "strat", {}, "", 1, 0}, {&sb, "noise", {}, "m", 0.5, 2}}, g, o)
                    .isOk());
    const Parsed p = parse(readAll(path));
    EXPECT_NE(p.head.find("WholeExtent=\"0 23 0 17 0 20\""), std::string::npos);
    EXPECT_NE(p.head.find("Origin=\"1000 2000 -10\""), std::string::npos);
    EXPECT_NE(p.head.find("Spacing=\"3 2 0.5\""), std::string::npos);
    EXPECT_NE(p.head.find("Direction=\"0 -1 0 1 0 0 0 0 1\""), std::string::npos);
    for (const char* field : {"strat_nodata", "noise_scale_factor", "noise_add_offset", "noise_units", "epsg"})
        EXPECT_NE(p.head.find(std::string("Name=\"") + field + "\""), std::string::npos) << field;
    EXPECT_EQ(p.head.find("noise_nodata"), std::string::npos);
    // Only some cells are nodata in strat and noise has none: no cell is hidden, and no
    // ghost array is written (a variable without nodata is never all nodata).
    EXPECT_EQ(p.head.find("vtkGhostType"), std::string::npos);
    ASSERT_EQ(p.arrays.size(), 6u);  // 3 pieces × 2 variables
    const uint64_t plane = 23 * 17;
    for (uint32_t piece = 0; piece < 3; ++piece) {
        const uint32_t z0 = piece * 7, z1 = std::min(20u, z0 + 7);
        EXPECT_NE(p.head.find("Extent=\"0 23 0 17 " + std::to_string(z0) + " " + std::to_string(z1) + "\""),
                  std::string::npos);
        const auto& sArr = p.arrays[2 * piece];
        const auto& nArr = p.arrays[2 * piece + 1];
        ASSERT_EQ(sArr.size(), plane * (z1 - z0));
        ASSERT_EQ(nArr.size(), 2 * plane * (z1 - z0));
        EXPECT_EQ(std::memcmp(sArr.data(), a.data() + plane * z0, sArr.size()), 0);
        EXPECT_EQ(std::memcmp(nArr.data(), b.data() + 2 * plane * z0, nArr.size()), 0);
    }
}

TEST(VtkImage, GhostArrayHidesCellsWhereEveryVariableIsNodata) {
    Volume a = layered({100, 100, 300}, 9);  // 3 MB: several blocks
    a.setNodata(0);
    MemorySlabSource s(a.view());
    const std::string path = tempPath("one.vti");
    ASSERT_TRUE(convert::writeVtkImage(path, {{&s, "", {}, "", 1, 0}}, std::nullopt).isOk());
    const Parsed p = parse(readAll(path));
    EXPECT_NE(p.head.find("Name=\"values\""), std::string::npos);
    EXPECT_NE(p.head.find("Name=\"nodata\""), std::string::npos);
    ASSERT_EQ(p.arrays.size(), 2u);
    ASSERT_EQ(p.arrays[0].size(), a.byteSize());
    EXPECT_EQ(std::memcmp(p.arrays[0].data(), a.data(), a.byteSize()), 0);
    uint64_t hidden = 0;
    for (uint64_t i = 0; i < a.desc().dims.voxels(); ++i) {
        ASSERT_EQ(p.arrays[1][i], a.data()[i] == 0 ? 32 : 0) << i;
        hidden += a.data()[i] == 0;
    }
    EXPECT_GT(hidden, 0u);
}

TEST(VtkImage, BadInputIsRefusedAndNothingIsWritten) {
    const Volume a = layered({8, 8, 8}, 1);
    const Volume b = layered({8, 8, 9}, 1);
    MemorySlabSource sa(a.view()), sb(b.view());
    const std::string path = tempPath("bad.vti");
    Status st = convert::writeVtkImage(path, {{&sa, "a", {}, "", 1, 0}, {&sb, "b", {}, "", 1, 0}}, std::nullopt);
    EXPECT_EQ(st.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(st.message().find("'b'"), std::string::npos) << st.message();
    Georeference flat;
    flat.voxelToCrs[10] = 0;  // the z axis maps to a point
    st = convert::writeVtkImage(path, {{&sa, "a", {}, "", 1, 0}}, flat);
    EXPECT_EQ(st.code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(convert::writeVtkImage(path, {}, std::nullopt).code(), ErrorCode::kInvalidArgument);
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_EQ(convert::writeVtkImage("/nonexistent-folder/x.vti", {{&sa, "a", {}, "", 1, 0}}, std::nullopt).code(),
              ErrorCode::kIoError);
}

TEST(VtkPolyData, PointsTrianglesAndElevation) {
    convert::VtkMesh m;
    m.points = {{0, 0, 1}, {1, 0, 2}, {0, 1, 3}, {1, 1, 4}};
    m.triangles = {{0, 1, 2}, {2, 1, 3}};
    m.value = 7;
    m.name = "Clay & <peat>";
    const std::string path = tempPath("m.vtp");
    ASSERT_TRUE(convert::writeVtkPolyData(path, m, nullptr).isOk());
    const Parsed p = parse(readAll(path));
    EXPECT_NE(p.head.find("NumberOfPoints=\"4\""), std::string::npos);
    EXPECT_NE(p.head.find("NumberOfPolys=\"2\""), std::string::npos);
    EXPECT_NE(p.head.find("Name=\"elevation\""), std::string::npos);
    EXPECT_NE(p.head.find("Name=\"unit_value\""), std::string::npos);
    ASSERT_EQ(p.arrays.size(), 4u);  // elevation, points, connectivity, offsets
    std::vector<double> z(4), xyz(12);
    std::vector<int64_t> conn(6), offs(2);
    ASSERT_EQ(p.arrays[0].size(), 32u);
    std::memcpy(z.data(), p.arrays[0].data(), 32);
    std::memcpy(xyz.data(), p.arrays[1].data(), 96);
    std::memcpy(conn.data(), p.arrays[2].data(), 48);
    std::memcpy(offs.data(), p.arrays[3].data(), 16);
    EXPECT_EQ(z, (std::vector<double>{1, 2, 3, 4}));
    EXPECT_EQ(xyz[9], 1.0);
    EXPECT_EQ(conn, (std::vector<int64_t>{0, 1, 2, 2, 1, 3}));
    EXPECT_EQ(offs, (std::vector<int64_t>{3, 6}));
    m.triangles.push_back({0, 1, 4});
    EXPECT_EQ(convert::writeVtkPolyData(tempPath("bad.vtp"), m, nullptr).code(), ErrorCode::kInvalidArgument);
    EXPECT_FALSE(std::filesystem::exists(tempPath("bad.vtp")));
    Georeference down;
    down.vertical = VerticalAxis::kDown;
    m.triangles.pop_back();
    ASSERT_TRUE(convert::writeVtkPolyData(path, m, &down).isOk());
    EXPECT_NE(readAll(path).find("Name=\"depth\""), std::string::npos);
}

}  // namespace
}  // namespace qs
