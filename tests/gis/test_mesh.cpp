// Unit meshes read back with CGAL's I/O and checked with CGAL's own predicates
// (valid polygon mesh, triangle mesh, closed and outward-oriented solids, no
// self-intersections), and the error bound checked independently: every vertex lies on
// the true surface and every covered column centre is within the bound.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <sstream>

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/boost/graph/helpers.h>

#include <filesystem>

#include "qs/convert/mesh.h"
#include "qs/qs.h"
#include "temp_files.h"
#include "test_support.h"

namespace qs {
namespace {

namespace fs = std::filesystem;
namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

using test::tempPath;

struct MeshCase {
    const char* name;
    const char* ext;
    double maxError;  // CRS metres
    bool solid;
    bool georef;
};

struct Model {
    QuadStack q;
    Georeference g;
    uint32_t value;
    UnitExtent extent;
};

Model makeModel() {
    test::LayeredParams p;
    p.dims = {40, 34, 48};
    p.seed = 21;
    Volume v = test::makeLayered(p);
    Model m{buildQuadStack(v.view()).value(), Georeference::fromOriginSpacing({120000, 480000, -12}, {100, 100, 0.5}),
            0, {}};
    m.g.epsg = 28992;
    // The unit with the largest footprint that still has holes.
    const auto palette = m.q.sections().palette;
    uint64_t best = 0;
    for (uint32_t value : palette) {
        UnitExtent e = unitExtent(m.q, value).value();
        const uint64_t n = e.presentColumns();
        if (n > best && n < e.runs.size()) best = n, m.value = value, m.extent = std::move(e);
    }
    return m;
}

class MeshTest : public ::testing::TestWithParam<MeshCase> {};

TEST_P(MeshTest, ValidManifoldWithinTheErrorBound) {
    const MeshCase& c = GetParam();
    static const Model model = makeModel();
    const Georeference* g = c.georef ? &model.g : nullptr;
    const double zScale = c.georef ? 0.5 : 1.0;  // metres per voxel along k
    const std::string path = tempPath(std::string(c.name) + c.ext);
    convert::MeshOptions o;
    o.maxError = c.maxError;
    o.solid = c.solid;
    auto st = convert::writeUnitMesh(path, model.extent, g, o);
    ASSERT_TRUE(st) << st.status().message();
    EXPECT_LE(st->maxError, c.maxError + 1e-9);
    if (c.maxError > 0)
        EXPECT_LT(st->verticesAfter, st->verticesBefore);
    else
        EXPECT_EQ(st->verticesAfter, st->verticesBefore);

    Mesh mesh;
    ASSERT_TRUE(CGAL::IO::read_polygon_mesh(path, mesh));
    EXPECT_EQ(mesh.number_of_vertices(), st->verticesAfter);
    EXPECT_EQ(mesh.number_of_faces(), st->facesAfter);
    EXPECT_TRUE(CGAL::is_valid_polygon_mesh(mesh));
    EXPECT_TRUE(CGAL::is_triangle_mesh(mesh));
    EXPECT_EQ(CGAL::is_closed(mesh), c.solid);
    if (c.solid) {
        EXPECT_TRUE(PMP::is_outward_oriented(mesh));
        EXPECT_GT(PMP::volume(mesh), 0.0);
    }
    if (st->splitVertices == 0) {
        EXPECT_FALSE(PMP::does_self_intersect(mesh));
    }
    // The CRS beside a georeferenced mesh: the .prj (ESRI WKT), none without a georeference.
    const std::string prj = fs::path(path).replace_extension(".prj").string();
    if (c.georef) {
        EXPECT_EQ(st->prjPath, prj);
        std::ifstream f(prj);
        const std::string wkt((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        EXPECT_EQ(wkt.rfind("PROJCS[\"RD_New\"", 0), 0u) << wkt;
        EXPECT_NE(wkt.find("PROJECTION[\"Double_Stereographic\"]"), std::string::npos) << wkt;  // ESRI's name
    } else {
        EXPECT_EQ(st->prjPath, "");
        EXPECT_FALSE(fs::exists(prj));
    }

    // Back to voxel space: vertices sit at column centres on the true top (or bottom).
    const UnitExtent& e = model.extent;
    auto toVoxel = [&](const Kernel::Point_3& p) {
        if (!g) return Vec3{p.x(), p.y(), p.z()};
        return crsToVoxel(*g, {p.x(), p.y(), p.z()}).value();
    };
    std::vector<Vec3> vox;
    for (auto v : mesh.vertices()) {
        const Vec3 p = toVoxel(mesh.point(v));
        const double fi = p[0] - 0.5, fj = p[1] - 0.5;
        ASSERT_NEAR(fi, std::round(fi), 1e-6);
        ASSERT_NEAR(fj, std::round(fj), 1e-6);
        const uint64_t col = e.index(uint32_t(std::lround(fi)), uint32_t(std::lround(fj)));
        ASSERT_GT(e.runs[col], 0u);
        const bool onTop = std::abs(p[2] - e.top[col]) < 1e-6, onBottom = std::abs(p[2] - e.bottom[col]) < 1e-6;
        ASSERT_TRUE(onTop || (c.solid && onBottom)) << p[2];
        vox.push_back(p);
    }
    // Top faces (normals up in voxel space): every column centre under them is within the bound.
    const double bound = c.maxError / zScale + 1e-6;
    double worst = 0;
    uint64_t covered = 0;
    std::vector<char> seen(e.runs.size(), 0);
    for (auto f : mesh.faces()) {
        std::array<Vec3, 3> t;
        int n = 0;
        for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) t[size_t(n++)] = vox[v.idx()];
        const double area = (t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[1][1] - t[0][1]) * (t[2][0] - t[0][0]);
        if (area <= 1e-9) continue;  // bottom faces and walls
        const double x0 = std::min({t[0][0], t[1][0], t[2][0]}), x1 = std::max({t[0][0], t[1][0], t[2][0]});
        const double y0 = std::min({t[0][1], t[1][1], t[2][1]}), y1 = std::max({t[0][1], t[1][1], t[2][1]});
        for (int j = int(std::ceil(y0 - 0.5)); j <= int(std::floor(y1 - 0.5)); ++j)
            for (int i = int(std::ceil(x0 - 0.5)); i <= int(std::floor(x1 - 0.5)); ++i) {
                const double px = i + 0.5, py = j + 0.5;
                auto o2 = [](const Vec3& a, const Vec3& b, double x, double y) {
                    return (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
                };
                const double l0 = o2(t[1], t[2], px, py) / area, l1 = o2(t[2], t[0], px, py) / area, l2 = 1 - l0 - l1;
                if (l0 < -1e-9 || l1 < -1e-9 || l2 < -1e-9) continue;
                const uint64_t col = e.index(uint32_t(i), uint32_t(j));
                ASSERT_GT(e.runs[col], 0u) << "the mesh covers an absent column";
                const double z = l0 * t[0][2] + l1 * t[1][2] + l2 * t[2][2];
                worst = std::max(worst, std::abs(z - e.top[col]));
                covered += !seen[col];
                seen[col] = 1;
            }
    }
    EXPECT_LE(worst, bound);
    if (c.solid)
        EXPECT_LE(worst * zScale, st->maxError + 1e-9);  // the measured error includes the bottom
    else
        EXPECT_NEAR(worst * zScale, st->maxError, 1e-9);
    // Coverage: every column that is a corner of a cell of four present columns.
    uint64_t corners = 0;
    for (uint32_t j = 0; j < e.height; ++j)
        for (uint32_t i = 0; i < e.width; ++i) {
            bool inCell = false;
            for (int dj = -1; dj <= 0 && !inCell; ++dj)
                for (int di = -1; di <= 0 && !inCell; ++di) {
                    const int ci = int(i) + di, cj = int(j) + dj;
                    if (ci < 0 || cj < 0 || ci + 1 >= int(e.width) || cj + 1 >= int(e.height)) continue;
                    inCell = e.present(ci, cj) && e.present(ci + 1, cj) && e.present(ci, cj + 1) &&
                             e.present(ci + 1, cj + 1);
                }
            corners += inCell;
        }
    EXPECT_EQ(covered, corners);
    EXPECT_EQ(corners + st->uncoveredColumns, e.presentColumns());
}

INSTANTIATE_TEST_SUITE_P(Meshes, MeshTest,
                         ::testing::Values(MeshCase{"full_ply", ".ply", 0.0, false, true},
                                           MeshCase{"simplified_obj", ".obj", 1.0, false, true},
                                           MeshCase{"simplified_off", ".off", 0.25, false, true},
                                           MeshCase{"voxel_units", ".ply", 2.0, false, false},
                                           MeshCase{"solid_full", ".off", 0.0, true, true},
                                           MeshCase{"solid_simplified", ".ply", 1.0, true, true},
                                           MeshCase{"simplified_stl", ".stl", 0.5, false, true},
                                           MeshCase{"full_ts", ".ts", 0.0, false, true},
                                           MeshCase{"solid_ts", ".ts", 0.25, true, true}),
                         [](const auto& info) { return std::string(info.param.name); });

std::string readText(const std::string& path) {
    std::ifstream f(path);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// GOCAD TSurf: the unit's name and colour in the header, the CRS, the axis unit and the
// vertical sense of the georeference, vertices numbered from 1, every triangle on them.
TEST(MeshTsurf, HeaderNamesTheUnitAndTheFrame) {
    const Model model = makeModel();
    convert::MeshOptions o;
    o.name = "Holocene {peat}";
    o.rgba = {255, 0, 51, 255};
    const std::string path = tempPath("named.ts");
    auto st = convert::writeUnitMesh(path, model.extent, &model.g, o);
    ASSERT_TRUE(st) << st.status().message();
    const std::string t = readText(path);
    EXPECT_EQ(t.rfind("GOCAD TSurf 1\nHEADER {\nname:Holocene  peat\n*solid*color:1 0 0.2 1\n}\n", 0), 0u) << t;
    EXPECT_NE(t.find("NAME \"EPSG:28992\"\nAXIS_NAME \"X\" \"Y\" \"Z\"\nAXIS_UNIT \"m\" \"m\" \"m\"\nZPOSITIVE Elevation\n"),
              std::string::npos);
    EXPECT_NE(t.find("TFACE\nVRTX 1 "), std::string::npos);
    EXPECT_EQ(t.substr(t.size() - 4), "END\n");
    uint64_t vrtx = 0, trgl = 0;
    std::istringstream lines(t);
    for (std::string line; std::getline(lines, line);) {
        vrtx += line.rfind("VRTX ", 0) == 0;
        trgl += line.rfind("TRGL ", 0) == 0;
    }
    EXPECT_EQ(vrtx, st->verticesAfter);
    EXPECT_EQ(trgl, st->facesAfter);

    // A depth axis in feet: ZPOSITIVE Depth, AXIS_UNIT "ft"; no georeference: "none".
    Georeference depth = Georeference::fromOriginSpacing({0, 0, 30}, {10, 10, 1}, 0.0, VerticalAxis::kDown);
    depth.linearUnit = "US survey foot";
    ASSERT_TRUE(convert::writeUnitMesh(path, model.extent, &depth, {}));
    const std::string d = readText(path);
    EXPECT_NE(d.find("name:surface\n"), std::string::npos);
    EXPECT_NE(d.find("NAME \"Default\"\nAXIS_NAME \"X\" \"Y\" \"Z\"\nAXIS_UNIT \"ft\" \"ft\" \"ft\"\nZPOSITIVE Depth\n"),
              std::string::npos) << d;
    ASSERT_TRUE(convert::writeUnitMesh(path, model.extent, nullptr, {}));
    EXPECT_NE(readText(path).find("AXIS_UNIT \"none\""), std::string::npos);
}

TEST(MeshFormats, UnknownExtensionIsRefusedAndNothingWritten) {
    const Model model = makeModel();
    const std::string path = tempPath("mesh.vtk");
    auto st = convert::writeUnitMesh(path, model.extent, &model.g, {});
    ASSERT_FALSE(st);
    EXPECT_NE(st.status().message().find(".ply, .obj, .off, .stl, .ts or .vtp"), std::string::npos);
    EXPECT_FALSE(fs::exists(path));
}

UnitExtent blockExtent(uint32_t w, uint32_t h, bool pinch) {
    UnitExtent e;
    e.width = w, e.height = h;
    e.top.assign(size_t(w) * h, 0);
    e.bottom.assign(size_t(w) * h, 0);
    e.runs.assign(size_t(w) * h, 0);
    for (uint32_t j = 0; j < h; ++j)
        for (uint32_t i = 0; i < w; ++i) {
            // pinch: two quadrants that share the column (w/2, h/2) only.
            const bool in = !pinch || (i <= w / 2 && j <= h / 2) || (i >= w / 2 && j >= h / 2);
            if (!in) continue;
            e.runs[e.index(i, j)] = 1;
            e.bottom[e.index(i, j)] = 2;
            e.top[e.index(i, j)] = 10 + (i + j) % 3;
        }
    return e;
}

TEST(Mesh, DiagonalTouchIsSplitIntoAManifold) {
    const UnitExtent e = blockExtent(8, 8, true);
    for (bool solid : {false, true}) {
        const std::string path = tempPath(solid ? "pinch_solid.off" : "pinch.off");
        convert::MeshOptions o;
        o.solid = solid;
        auto st = convert::writeUnitMesh(path, e, nullptr, o);
        ASSERT_TRUE(st) << st.status().message();
        EXPECT_EQ(st->splitVertices, 1u);
        Mesh mesh;
        ASSERT_TRUE(CGAL::IO::read_polygon_mesh(path, mesh));
        EXPECT_TRUE(CGAL::is_valid_polygon_mesh(mesh));
        EXPECT_EQ(CGAL::is_closed(mesh), solid);
        auto components = mesh.add_property_map<Mesh::Face_index, std::size_t>("f:component", 0).first;
        EXPECT_EQ(PMP::connected_components(mesh, components), 2u);
    }
}

TEST(Mesh, FlatBlockSimplifiesToAFewTriangles) {
    UnitExtent e = blockExtent(30, 20, false);
    std::fill(e.top.begin(), e.top.end(), 7u);
    convert::MeshOptions o;
    o.maxError = 0.01;
    o.solid = true;
    auto st = convert::writeUnitMesh(tempPath("flat.ply"), e, nullptr, o);
    ASSERT_TRUE(st) << st.status().message();
    Mesh mesh;
    ASSERT_TRUE(CGAL::IO::read_polygon_mesh(tempPath("flat.ply"), mesh));
    EXPECT_TRUE(CGAL::is_closed(mesh));
    EXPECT_FALSE(PMP::does_self_intersect(mesh));
    EXPECT_NEAR(PMP::volume(mesh), 29.0 * 19.0 * 5.0, 1e-6);  // 29 x 19 cells, 7 - 2 voxels thick
    EXPECT_LT(st->maxError, 1e-9);
    EXPECT_EQ(st->facesBefore, 2u * (2 * 29 * 19) + 2 * (2 * (29 + 19)));
    // The border is kept for a solid (its walls), the flat interior collapses: about one
    // triangle per border vertex on the top and the bottom, two per wall segment.
    EXPECT_LT(st->facesAfter, 500u);
}

TEST(Mesh, RejectsNothingToMeshAndUnknownFormats) {
    UnitExtent e = blockExtent(1, 5, false);
    EXPECT_EQ(convert::writeUnitMesh(tempPath("line.ply"), e, nullptr).status().code(), ErrorCode::kInvalidArgument);
    e = blockExtent(4, 4, false);
    EXPECT_EQ(convert::writeUnitMesh(tempPath("m.vtk"), e, nullptr).status().code(), ErrorCode::kInvalidArgument);
    EXPECT_FALSE(fs::exists(tempPath("line.ply")));
}

}  // namespace
}  // namespace qs
