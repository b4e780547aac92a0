// .vdb test files written with OpenVDB's API, and grids read back with it.
#include "vdb_fixtures.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <stdexcept>

namespace qs::test {

namespace {

namespace vdb = openvdb;

constexpr int32_t kOx = -5, kOy = 3, kOz = 10;  // strata: offset origin

void write(const std::string& path, const vdb::GridPtrVec& grids) {
    vdb::io::File f(path);
    f.write(grids);
    f.close();
}

// An empty grid named `name` with background value `background`.
template <typename GridT>
typename GridT::Ptr namedGrid(const std::string& name, const typename GridT::ValueType& background) {
    auto g = GridT::create(background);
    g->setName(name);
    return g;
}

// Calls voxel(x, y, z) for the voxels of a w × h × d box from the origin.
template <typename Voxel>
void forBox(int w, int h, int d, Voxel&& voxel) {
    for (int z = 0; z < d; ++z)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) voxel(x, y, z);
}

vdb::Int32Grid::Ptr strata() {
    auto g = namedGrid<vdb::Int32Grid>("strata", 0);
    auto acc = g->getAccessor();
    // 23 × 17 × 19 voxels from the origin: four layers whose tops wave in x and y.
    forBox(23, 17, 19, [&](int x, int y, int z) {
        const int t1 = 4 + (x % 5) / 2, t2 = 9 + (y % 4), t3 = 14 + ((x + y) % 3);
        const int v = z < t1 ? 3 : z < t2 ? 7 : z < t3 ? 2 : 0;
        if (v) acc.setValue(vdb::Coord(kOx + x, kOy + y, kOz + z), v);
    });
    // An active tile of a whole leaf (the 8³ cube at (0, 8, 16)) inside the box, and
    // inactive voxels with values other than the background where the layers leave air
    // below the box's top (t3 = 14 where (x + y) % 3 == 0).
    g->tree().addTile(1, vdb::Coord(0, 8, 16), 5, true);
    acc.setValueOff(vdb::Coord(kOx + 1, kOy + 2, kOz + 15), 9);
    acc.setValueOff(vdb::Coord(kOx + 20, kOy + 1, kOz + 14), 11);
    return g;
}

vdb::FloatGrid::Ptr density() {
    auto g = namedGrid<vdb::FloatGrid>("density", 0.0f);
    auto acc = g->getAccessor();
    forBox(11, 7, 9, [&](int x, int y, int z) { acc.setValue(vdb::Coord(x, y, z), float(x + y + z) / 24.0f); });
    return g;
}

vdb::Vec3SGrid::Ptr velocity() {
    auto g = namedGrid<vdb::Vec3SGrid>("velocity", vdb::Vec3s(0.0f));
    auto acc = g->getAccessor();
    for (int i = 0; i < 10; ++i) acc.setValue(vdb::Coord(i, 0, 0), vdb::Vec3s(float(i), 0.0f, 1.0f));
    return g;
}

template <typename GridT>
VdbDump dumpTyped(const GridT& g, std::array<int32_t, 3> o, Dims d) {
    VdbDump r;
    r.valueType = g.valueType();
    r.name = g.getName();
    r.background = double(g.background());
    r.activeVoxels = g.activeVoxelCount();
    const vdb::CoordBBox bb = g.evalActiveVoxelBoundingBox();
    r.bboxMin = {bb.min()[0], bb.min()[1], bb.min()[2]};
    r.bboxMax = {bb.max()[0], bb.max()[1], bb.max()[2]};
    auto acc = g.getConstAccessor();
    for (uint32_t z = 0; z < d.d; ++z)
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x) {
                const vdb::Coord c(o[0] + int32_t(x), o[1] + int32_t(y), o[2] + int32_t(z));
                r.values.push_back(double(acc.getValue(c)));
                r.active.push_back(acc.isValueOn(c) ? 1 : 0);
            }
    return r;
}

}  // namespace

void writeVdbFixtures(const std::string& dir) {
    vdb::initialize();
    write(dir + "/grids.vdb", {density(), strata(), velocity()});
    write(dir + "/vectors.vdb", {velocity()});
    write(dir + "/floats.vdb", {density()});
    auto s = namedGrid<vdb::Int32Grid>("signed", 0);
    for (int x = 0; x < 8; ++x) s->tree().setValue(vdb::Coord(x, 0, 0), x - 3);
    write(dir + "/negative.vdb", {s});
    write(dir + "/empty.vdb", {namedGrid<vdb::Int32Grid>("nothing", 0)});
}

VdbDump dumpVdb(const std::string& path, const std::string& grid, std::array<int32_t, 3> origin, Dims dims) {
    vdb::initialize();
    vdb::io::File f(path);
    f.open(false);
    vdb::GridBase::Ptr g;
    const vdb::GridPtrVecPtr grids = f.getGrids();
    for (const auto& m : *grids)
        if (grid.empty() || m->getName() == grid) {
            g = m;
            break;
        }
    if (!g) throw std::runtime_error("no grid '" + grid + "' in " + path);
    if (auto p = vdb::gridPtrCast<vdb::Int32Grid>(g)) return dumpTyped(*p, origin, dims);
    if (auto p = vdb::gridPtrCast<vdb::FloatGrid>(g)) return dumpTyped(*p, origin, dims);
    throw std::runtime_error("grid '" + g->getName() + "' is neither int32 nor float");
}

}  // namespace qs::test
