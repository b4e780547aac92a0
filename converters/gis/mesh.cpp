// Unit meshes with CGAL: Surface_mesh, Surface_mesh_simplification (edge collapse with a
// placement and cost that bound the vertical error against the true surface samples),
// and CGAL's polygon mesh I/O. The contract is in qs/convert/mesh.h. CGAL stays in this
// translation unit.
//
// The mesh is built and simplified in voxel space (x = i + 1/2, y = j + 1/2, z = voxel
// height), where every vertex position identifies its column exactly, and mapped to the
// CRS only when written: the map is affine, so heights interpolated over a triangle map
// to the heights interpolated over the mapped triangle.
#include "qs/convert/mesh.h"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_profile.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <vector>

#include "qs/convert/atomic_file.h"
#include "qs/convert/grid.h"
#include "qs/convert/vtk.h"
#include "qs/geo.h"

namespace qs::convert {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Vertex = Mesh::Vertex_index;
using Halfedge = Mesh::Halfedge_index;
namespace SMS = CGAL::Surface_mesh_simplification;

constexpr double kInsideTolerance = 1e-9;  // barycentric slack: samples on shared edges count

double orient2d(const Point& a, const Point& b, const Point& c) {
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// The extent's heights looked up by a vertex position (x = i + 1/2, y = j + 1/2).
struct Samples {
    const UnitExtent& ext;
    uint64_t column(const Point& p) const { return ext.index(uint32_t(p.x()), uint32_t(p.y())); }
    double bottomAt(const Point& p) const { return double(ext.bottom[column(p)]); }
};

struct Triangle {
    std::array<Point, 3> p;
};

// Calls visit(column, errTop, errBottom) for each column centre covered by a triangle
// (a centre on an edge shared by two triangles is visited twice; the maximum is the
// same), with the vertical error of the triangle there. Stops when visit returns false.
template <typename Visit>
bool forCoveredSamples(const Samples& s, const Triangle& t, bool withBottom, Visit&& visit) {
    const double minX = std::min({t.p[0].x(), t.p[1].x(), t.p[2].x()});
    const double maxX = std::max({t.p[0].x(), t.p[1].x(), t.p[2].x()});
    const double minY = std::min({t.p[0].y(), t.p[1].y(), t.p[2].y()});
    const double maxY = std::max({t.p[0].y(), t.p[1].y(), t.p[2].y()});
    const int64_t i0 = int64_t(std::ceil(minX - 0.5)), i1 = int64_t(std::floor(maxX - 0.5));
    const int64_t j0 = int64_t(std::ceil(minY - 0.5)), j1 = int64_t(std::floor(maxY - 0.5));
    const double area = orient2d(t.p[0], t.p[1], t.p[2]);
    const double b0 = withBottom ? s.bottomAt(t.p[0]) : 0, b1 = withBottom ? s.bottomAt(t.p[1]) : 0,
                 b2 = withBottom ? s.bottomAt(t.p[2]) : 0;
    for (int64_t j = j0; j <= j1; ++j)
        for (int64_t i = i0; i <= i1; ++i) {
            const Point q(double(i) + 0.5, double(j) + 0.5, 0);
            const double l0 = orient2d(q, t.p[1], t.p[2]) / area;
            const double l1 = orient2d(t.p[0], q, t.p[2]) / area;
            const double l2 = 1.0 - l0 - l1;
            if (l0 < -kInsideTolerance || l1 < -kInsideTolerance || l2 < -kInsideTolerance) continue;
            const uint64_t c = s.ext.index(uint32_t(i), uint32_t(j));
            if (!s.ext.runs[c]) {  // cannot happen while the footprint is kept; refuse anyway
                if (!visit(c, INFINITY, INFINITY)) return false;
                continue;
            }
            const double et = std::abs(l0 * t.p[0].z() + l1 * t.p[1].z() + l2 * t.p[2].z() - double(s.ext.top[c]));
            const double eb = withBottom ? std::abs(l0 * b0 + l1 * b1 + l2 * b2 - double(s.ext.bottom[c])) : 0.0;
            if (!visit(c, et, eb)) return false;
        }
    return true;
}

// Removal of vertex r by collapsing it onto its neighbour k (k keeps its position).
//   fan():   the triangles that replace r's star, or false when the collapse would change
//            the footprint or fold a triangle in plan view. O(star).
//   local(): the vertical error at r's own column centre (a lower bound of the exact error,
//            the cost CGAL orders the collapses by). O(star).
//   exact(): the maximum vertical error over every column centre under the new triangles,
//            or nullopt beyond the bound. O(area of the star).
class CollapseCheck {
public:
    CollapseCheck(const Samples& s, double bound, bool solid) : mS(s), mBound(bound), mSolid(solid) {}

    bool fan(const Mesh& m, Vertex r, Vertex k, std::vector<Triangle>& tris) const {
        const Point& pr = m.point(r);
        const Point& pk = m.point(k);
        if (m.is_border(r)) {
            // Only along a straight border segment, onto one of its two border neighbours.
            if (mSolid) return false;
            std::optional<Vertex> in, out;
            int borders = 0;
            for (Halfedge h : CGAL::halfedges_around_target(r, m)) {
                if (m.is_border(h)) in = m.source(h), ++borders;
                if (m.is_border(m.opposite(h))) out = m.source(h), ++borders;
            }
            if (borders != 2 || !in || !out) return false;
            const Vertex other = *in == k ? *out : *out == k ? *in : Vertex();
            if (other == Vertex()) return false;
            const Point& pu = m.point(other);
            const double dot = (pk.x() - pr.x()) * (pu.x() - pr.x()) + (pk.y() - pr.y()) * (pu.y() - pr.y());
            if (orient2d(pr, pk, pu) != 0.0 || !(dot < 0.0)) return false;
        }
        tris.clear();
        for (Halfedge h : CGAL::halfedges_around_target(r, m)) {
            if (m.is_border(h)) continue;
            // Face of h: (source(h) -> r -> next) in order; k in it means it vanishes.
            const Vertex a = m.source(h), c = m.target(m.next(h));
            if (a == k || c == k) continue;
            Triangle t{{m.point(a), pk, m.point(c)}};
            if (!(orient2d(t.p[0], t.p[1], t.p[2]) > 0.0)) return false;
            tris.push_back(t);
        }
        return !tris.empty();
    }

    std::optional<double> local(const Mesh& m, Vertex r, Vertex k) const {
        if (!fan(m, r, k, mTris)) return std::nullopt;
        const Point& pr = m.point(r);
        double worst = INFINITY;  // r not under the fan: only on a border, where exact() decides
        for (const Triangle& t : mTris) {
            const double area = orient2d(t.p[0], t.p[1], t.p[2]);
            const double l0 = orient2d(pr, t.p[1], t.p[2]) / area, l1 = orient2d(t.p[0], pr, t.p[2]) / area;
            const double l2 = 1.0 - l0 - l1;
            if (l0 < -kInsideTolerance || l1 < -kInsideTolerance || l2 < -kInsideTolerance) continue;
            double e = std::abs(l0 * t.p[0].z() + l1 * t.p[1].z() + l2 * t.p[2].z() - pr.z());
            if (mSolid)
                e = std::max(e, std::abs(l0 * mS.bottomAt(t.p[0]) + l1 * mS.bottomAt(t.p[1]) +
                                         l2 * mS.bottomAt(t.p[2]) - mS.bottomAt(pr)));
            worst = e;
            break;
        }
        if (worst == INFINITY) worst = 0;  // r on a straight border: the fan's edge passes through it
        if (worst > mBound) return std::nullopt;
        return worst;
    }

    std::optional<double> exact(const Mesh& m, Vertex r, Vertex k) const {
        if (!fan(m, r, k, mTris)) return std::nullopt;
        double worst = 0;
        for (const Triangle& t : mTris) {
            const bool ok = forCoveredSamples(mS, t, mSolid, [&](uint64_t, double et, double eb) {
                worst = std::max({worst, et, eb});
                return worst <= mBound;
            });
            if (!ok) return std::nullopt;
        }
        return worst;
    }

private:
    const Samples& mS;
    double mBound;
    bool mSolid;
    mutable std::vector<Triangle> mTris;
};

// Placement: keep one endpoint where it is (half-edge collapse), the one whose removal
// of the other endpoint has the smaller local error; none when neither direction is
// possible.
struct KeepEndpointPlacement {
    const CollapseCheck* check;
    template <typename Profile>
    boost::optional<typename Profile::Point> operator()(const Profile& p) const {
        const Mesh& m = p.surface_mesh();
        const std::optional<double> removeV0 = check->local(m, p.v0(), p.v1());
        const std::optional<double> removeV1 = check->local(m, p.v1(), p.v0());
        if (!removeV0 && !removeV1) return boost::none;
        const bool keepV1 = removeV0 && (!removeV1 || *removeV0 <= *removeV1);
        return keepV1 ? p.p1() : p.p0();
    }
};

// Cost: the local error of the collapse (the flattest places go first), shorter edges
// first among equal errors. Called whenever an edge's neighbourhood changed.
struct LocalErrorCost {
    const CollapseCheck* check;
    template <typename Profile>
    boost::optional<typename Profile::FT> operator()(const Profile& p,
                                                     const boost::optional<typename Profile::Point>& placement) const {
        if (!placement) return boost::none;
        const bool keepV1 = *placement == p.p1();
        const auto e = keepV1 ? check->local(p.surface_mesh(), p.v0(), p.v1())
                              : check->local(p.surface_mesh(), p.v1(), p.v0());
        if (!e) return boost::none;
        return *e + 1e-9 * CGAL::squared_distance(p.p0(), p.p1());
    }
};

// The bound: CGAL calls the filter once, just before collapsing an edge, with the
// placement computed on the current mesh; it lets the collapse through only when every
// column centre under the changed triangles stays within the bound.
struct ExactErrorFilter {
    const CollapseCheck* check;
    template <typename Profile>
    boost::optional<typename Profile::Point> operator()(const Profile& p,
                                                        boost::optional<typename Profile::Point> placement) const {
        if (!placement) return boost::none;
        const bool keepV1 = *placement == p.p1();
        const auto e = keepV1 ? check->exact(p.surface_mesh(), p.v0(), p.v1())
                              : check->exact(p.surface_mesh(), p.v1(), p.v0());
        if (!e) return boost::none;
        return placement;
    }
};

// The bound is enforced by the filter; the simplification runs until no edge can be
// collapsed.
struct UntilNoCollapse {
    template <typename Profile>
    bool operator()(const double&, const Profile&, std::size_t, std::size_t) const {
        return false;
    }
};

// Full-resolution mesh of the top: vertices at present column centres, two triangles per
// cell of four present columns; a centre shared by exactly two diagonal cells is split.
Mesh buildTopMesh(const UnitExtent& ext, uint64_t& split, uint64_t& uncovered, uint64_t& failed) {
    const uint32_t w = ext.width, h = ext.height;
    auto present = [&](int64_t i, int64_t j) {
        return i >= 0 && j >= 0 && i < int64_t(w) && j < int64_t(h) && ext.runs[ext.index(uint32_t(i), uint32_t(j))];
    };
    // Cell (i, j) spans column centres i..i+1, j..j+1.
    auto cell = [&](int64_t i, int64_t j) {
        return present(i, j) && present(i + 1, j) && present(i, j + 1) && present(i + 1, j + 1);
    };
    Mesh m;
    std::vector<std::array<Vertex, 2>> vid(size_t(w) * h, {Vertex(), Vertex()});
    split = uncovered = failed = 0;
    // Copy of column (i, j)'s vertex used by a cell in the row above it (dj = 0) or below
    // it (dj = -1).
    auto vertexFor = [&](uint32_t i, uint32_t j, int dj) {
        const bool ne = cell(i, j), nw = cell(int64_t(i) - 1, j), sw = cell(int64_t(i) - 1, int64_t(j) - 1),
                   se = cell(i, int64_t(j) - 1);
        const bool splitHere = (ne && sw && !nw && !se) || (nw && se && !ne && !sw);
        // With a split, the cells of the lower row (dj = -1) use the second copy.
        const int copy = splitHere && dj < 0 ? 1 : 0;
        Vertex& v = vid[ext.index(i, j)][size_t(copy)];
        if (v == Vertex()) {
            v = m.add_vertex(Point(i + 0.5, j + 0.5, double(ext.top[ext.index(i, j)])));
            if (copy == 1) ++split;
        }
        return v;
    };
    for (uint32_t j = 0; j + 1 < h; ++j)
        for (uint32_t i = 0; i + 1 < w; ++i) {
            if (!cell(i, j)) continue;
            const Vertex a = vertexFor(i, j, 0), b = vertexFor(i + 1, j, 0), c = vertexFor(i + 1, j + 1, -1),
                         d = vertexFor(i, j + 1, -1);
            const double zac = std::abs(m.point(a).z() - m.point(c).z()), zbd = std::abs(m.point(b).z() - m.point(d).z());
            const std::array<std::array<Vertex, 3>, 2> tris =
                zac <= zbd ? std::array<std::array<Vertex, 3>, 2>{{{a, b, c}, {a, c, d}}}
                           : std::array<std::array<Vertex, 3>, 2>{{{a, b, d}, {b, c, d}}};
            for (const auto& t : tris)
                if (m.add_face(t[0], t[1], t[2]) == Mesh::null_face()) ++failed;
        }
    for (uint32_t j = 0; j < h; ++j)
        for (uint32_t i = 0; i < w; ++i)
            if (present(i, j) && vid[ext.index(i, j)][0] == Vertex()) ++uncovered;
    return m;
}

double measuredError(const Mesh& m, const Samples& s, bool solid) {
    double worst = 0;
    for (auto f : m.faces()) {
        const Halfedge h = m.halfedge(f);
        const Triangle t{{m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h)))}};
        forCoveredSamples(s, t, solid, [&](uint64_t, double et, double eb) {
            worst = std::max({worst, et, eb});
            return true;
        });
    }
    return worst;
}

// A name or CRS label on one GOCAD header line: no line breaks, no braces or quotes.
std::string gocadText(std::string s, const char* fallback) {
    for (char& c : s)
        if (c == '\n' || c == '\r' || c == '{' || c == '}' || c == '"') c = ' ';
    const auto b = s.find_first_not_of(' '), e = s.find_last_not_of(' ');
    return b == std::string::npos ? fallback : s.substr(b, e - b + 1);
}

// The GOCAD AXIS_UNIT of a georeference's linear unit (EPSG unit names).
std::string gocadUnit(const Georeference* g) {
    if (!g) return "none";
    std::string u = g->linearUnit;
    for (char& c : u) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (u == "metre" || u == "meter" || u == "m") return "m";
    if (u.find("foot") != std::string::npos || u == "ft") return "ft";
    return gocadText(g->linearUnit, "none");
}

// GOCAD TSurf 1 (see qs/convert/mesh.h): header, coordinate system, one TFACE.
bool writeTsurf(std::ostream& os, const Mesh& m, const MeshOptions& o, const Georeference* g) {
    os.precision(4);  // colour components, then 17 significant digits for coordinates
    const auto& c = o.rgba;
    os << "GOCAD TSurf 1\nHEADER {\nname:" << gocadText(o.name, "surface") << "\n*solid*color:" << c[0] / 255.0
       << ' ' << c[1] / 255.0 << ' ' << c[2] / 255.0 << ' ' << c[3] / 255.0 << "\n}\n";
    std::string crs = "Default";
    if (g && g->epsg) crs = "EPSG:" + std::to_string(g->epsg);
    const std::string unit = gocadUnit(g);
    os.precision(17);
    os << "GOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME \"" << crs << "\"\nAXIS_NAME \"X\" \"Y\" \"Z\"\nAXIS_UNIT \""
       << unit << "\" \"" << unit << "\" \"" << unit << "\"\nZPOSITIVE "
       << (g && g->vertical == VerticalAxis::kDown ? "Depth" : "Elevation") << "\nEND_ORIGINAL_COORDINATE_SYSTEM\nTFACE\n";
    for (Vertex v : m.vertices()) {
        const Point& p = m.point(v);
        os << "VRTX " << v.idx() + 1 << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
    for (auto f : m.faces()) {
        const Halfedge h = m.halfedge(f);
        os << "TRGL " << m.source(h).idx() + 1 << ' ' << m.target(h).idx() + 1 << ' '
           << m.target(m.next(h)).idx() + 1 << '\n';
    }
    os << "END\n";
    return bool(os);
}

double determinant3(const Georeference& g) {
    const auto& a = g.voxelToCrs;
    return a[0] * (a[5] * a[10] - a[6] * a[9]) - a[1] * (a[4] * a[10] - a[6] * a[8]) +
           a[2] * (a[4] * a[9] - a[5] * a[8]);
}

}  // namespace

Expected<MeshStats> writeUnitMesh(const std::string& path, const UnitExtent& extent, const Georeference* georef,
                                  const MeshOptions& options) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (std::find(std::begin(kMeshExtensions), std::end(kMeshExtensions), ext) == std::end(kMeshExtensions))
        return Status(ErrorCode::kInvalidArgument,
                      "unsupported mesh format '" + ext + "' for '" + path + "' (expected .ply, .obj, .off, .stl, .ts or .vtp)");
    if (!(options.maxError >= 0) || !std::isfinite(options.maxError))
        return Status(ErrorCode::kInvalidArgument, "the maximum error must be a finite number >= 0");
    // Voxel units of the bound: the CRS length of one voxel step along k.
    double zScale = 1.0;
    if (georef) {
        const auto& a = georef->voxelToCrs;
        zScale = std::sqrt(a[2] * a[2] + a[6] * a[6] + a[10] * a[10]);
        if (!(zScale > 0)) return Status(ErrorCode::kInvalidArgument, "the georeference has a zero vertical spacing");
    }
    const auto t0 = std::chrono::steady_clock::now();
    MeshStats st;
    uint64_t failed = 0;
    Mesh m = buildTopMesh(extent, st.splitVertices, st.uncoveredColumns, failed);
    if (failed)
        return Status(ErrorCode::kInvalidArgument, "the mesh of the unit is not a 2-manifold (internal error)");
    if (m.number_of_faces() == 0)
        return Status(ErrorCode::kInvalidArgument,
                      "the unit has no cell of four neighbouring columns: there is no surface to mesh");
    const Samples samples{extent};
    st.verticesBefore = m.number_of_vertices();
    st.facesBefore = m.number_of_faces();
    if (options.solid) {  // the full-resolution solid: two copies plus two wall triangles per border edge
        const auto borders = std::count_if(m.halfedges().begin(), m.halfedges().end(),
                                           [&](Halfedge h) { return m.is_border(h); });
        st.verticesBefore *= 2;
        st.facesBefore = 2 * st.facesBefore + 2 * uint64_t(borders);
    }
    if (options.maxError > 0) {
        const CollapseCheck check(samples, options.maxError / zScale, options.solid);
        SMS::edge_collapse(m, UntilNoCollapse(),
                           CGAL::parameters::get_cost(LocalErrorCost{&check})
                               .get_placement(KeepEndpointPlacement{&check})
                               .filter(ExactErrorFilter{&check}));
        m.collect_garbage();
    }
    st.maxError = measuredError(m, samples, options.solid) * zScale;

    // Output mesh in world coordinates (top, then bottom and walls for a solid).
    const bool flip = georef && determinant3(*georef) < 0;
    auto world = [&](double x, double y, double z) {
        if (!georef) return Point(x, y, z);
        const Vec3 p = voxelToCrs(*georef, {x, y, z});
        return Point(p[0], p[1], p[2]);
    };
    Mesh out;
    std::vector<Vertex> top(m.number_of_vertices()), bottom;
    for (Vertex v : m.vertices()) {
        const Point& p = m.point(v);
        top[v.idx()] = out.add_vertex(world(p.x(), p.y(), p.z()));
    }
    if (options.solid) {
        bottom.resize(m.number_of_vertices());
        for (Vertex v : m.vertices()) {
            const Point& p = m.point(v);
            bottom[v.idx()] = out.add_vertex(world(p.x(), p.y(), samples.bottomAt(p)));
        }
    }
    bool ok = true;
    auto face = [&](Vertex a, Vertex b, Vertex c) {
        const auto f = flip ? out.add_face(a, c, b) : out.add_face(a, b, c);
        ok = ok && f != Mesh::null_face();
    };
    for (auto f : m.faces()) {
        const Halfedge h = m.halfedge(f);
        const Vertex a = m.source(h), b = m.target(h), c = m.target(m.next(h));
        face(top[a.idx()], top[b.idx()], top[c.idx()]);
        if (options.solid) face(bottom[a.idx()], bottom[c.idx()], bottom[b.idx()]);
    }
    if (options.solid)
        for (Halfedge hb : m.halfedges()) {
            if (!m.is_border(hb)) continue;
            // The face's halfedge runs a -> b with the unit on its left; the wall faces right.
            const Vertex a = m.target(hb), b = m.source(hb);
            face(top[a.idx()], bottom[a.idx()], bottom[b.idx()]);
            face(top[a.idx()], bottom[b.idx()], top[b.idx()]);
        }
    if (!ok) return Status(ErrorCode::kInvalidArgument, "the mesh of the unit is not a 2-manifold (internal error)");
    st.verticesAfter = out.number_of_vertices();
    st.facesAfter = out.number_of_faces();
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (ext == ".vtp") {
        VtkMesh vm;
        vm.value = options.value;
        vm.name = options.name.empty() ? "surface" : options.name;
        vm.rgba = options.rgba;
        for (Vertex v : out.vertices()) {
            const Point& p = out.point(v);
            vm.points.push_back({p.x(), p.y(), p.z()});
        }
        for (auto f : out.faces()) {
            std::array<uint32_t, 3> t{};
            int k = 0;
            for (Vertex v : CGAL::vertices_around_face(out.halfedge(f), out)) t[size_t(k++)] = uint32_t(v.idx());
            vm.triangles.push_back(t);
        }
        QS_RETURN_IF_ERROR(writeVtkPolyData(path, vm, georef));
        if (georef) {
            QS_ASSIGN_OR_RETURN(st.prjPath, writePrj(path, *georef));
        }
        return st;
    }
    QS_ASSIGN_OR_RETURN(AtomicOutput file, AtomicOutput::create(path));
    bool written = false;
    if (ext == ".ts") {
        std::ofstream os(file.path());
        written = writeTsurf(os, out, options, georef) && os.good();
    } else if (ext == ".stl") {
        written = CGAL::IO::write_STL(file.path(), out,
                                      CGAL::parameters::use_binary_mode(false).stream_precision(17));
    } else {
        written = CGAL::IO::write_polygon_mesh(file.path(), out, CGAL::parameters::stream_precision(17));
    }
    if (!written) return Status(ErrorCode::kIoError, "cannot write the mesh to '" + path + "'");
    QS_RETURN_IF_ERROR(file.commit());
    // Mesh formats have no CRS field: the CRS goes beside the mesh, as for shapefiles.
    if (georef) {
        QS_ASSIGN_OR_RETURN(st.prjPath, writePrj(path, *georef));
    }
    return st;
}

}  // namespace qs::convert
