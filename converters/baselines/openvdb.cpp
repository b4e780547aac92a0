// Everything that includes OpenVDB (one translation unit, for compile time): the
// "openvdb" representation (an Int32Grid, pruned; memory = Grid::memUsage(), file = a
// .vdb stream with OpenVDB's default compression) and the .vdb converters of vdb.h.
#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Count.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/Prune.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <streambuf>

#include "baselines.h"
#include "qs/convert/box_source.h"
#include "qs/convert/vdb.h"
#include "qs/io.h"

namespace qs::convert {

namespace {

namespace vdb = openvdb;
using vdb::Coord;
using vdb::CoordBBox;

void initOpenVdb() {
    static std::once_flag once;
    std::call_once(once, [] { vdb::initialize(); });
}

Status vdbError(const std::string& context, const std::exception& e) {
    return {ErrorCode::kIoError, context + ": " + e.what()};
}

// An input stream over bytes in memory, without copying them.
class SpanBuf : public std::streambuf {
public:
    explicit SpanBuf(std::span<const uint8_t> b) {
        char* p = const_cast<char*>(reinterpret_cast<const char*>(b.data()));
        setg(p, p, p + b.size());
    }

protected:
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
        char* target = (dir == std::ios_base::beg ? eback() : dir == std::ios_base::cur ? gptr() : egptr()) + off;
        if (target < eback() || target > egptr()) return pos_type(off_type(-1));
        setg(eback(), target, egptr());
        return pos_type(target - eback());
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode m) override { return seekoff(off_type(pos), std::ios_base::beg, m); }
};

std::string attrName(AttrType t) { return std::string(attrTypeName(t)); }

// --- volume -> Int32Grid -------------------------------------------------------------

// u8 and u16 volumes: OpenVDB's own conversion, as a VDB user would write it.
template <typename T>
vdb::Int32Grid::Ptr gridFromVolumeTyped(const VolumeView& v, int32_t background) {
    auto grid = vdb::Int32Grid::create(background);
    const Dims& d = v.dims();
    const CoordBBox bbox(Coord(0, 0, 0), Coord(int32_t(d.w) - 1, int32_t(d.h) - 1, int32_t(d.d) - 1));
    // Dense wraps the caller's voxels (x fastest = LayoutXYZ); copyFromDense only reads them.
    vdb::tools::Dense<T, vdb::tools::LayoutXYZ> dense(bbox, const_cast<T*>(reinterpret_cast<const T*>(v.data())));
    vdb::tools::copyFromDense(dense, *grid, int32_t(0));
    vdb::tools::prune(grid->tree());
    return grid;
}

// Whether every entry of an internal node is a tile of one value and state (exact).
template <typename NodeT>
bool exactlyConstant(const NodeT& node, int32_t& value, bool& state) {
    if (!node.getChildMask().isOff()) return false;
    auto it = node.cbeginValueAll();
    value = *it, state = it.isValueOn();
    for (; it; ++it)
        if (*it != value || it.isValueOn() != state) return false;
    return true;
}

// u32 volumes: the same tree built with exact comparisons. OpenVDB's tolerance tests
// (copyFromDense, prune) subtract int32 values, which overflows once the bit-cast
// values span 2^31 or more and then merges voxels that differ.
template <>
vdb::Int32Grid::Ptr gridFromVolumeTyped<uint32_t>(const VolumeView& v, int32_t background) {
    using LeafT = vdb::Int32Tree::LeafNodeType;
    using Node2 = vdb::Int32Tree::RootNodeType::ChildNodeType;  // internal nodes of 32³ Node1
    using Node1 = Node2::ChildNodeType;                          // internal nodes of 16³ leaves
    static_assert(LeafT::DIM == 8);
    auto grid = vdb::Int32Grid::create(background);
    const Dims& d = v.dims();
    const uint32_t nx = (d.w + 7) / 8, ny = (d.h + 7) / 8, nz = (d.d + 7) / 8;
    const uint64_t n = uint64_t(nx) * ny * nz;
    std::vector<LeafT*> leaves(n, nullptr);
    std::vector<std::pair<int32_t, bool>> tiles(n, {background, false});
    qs::detail::parallelFor(n, 0, [&](uint64_t i) {
        const uint32_t x0 = 8 * uint32_t(i % nx), y0 = 8 * uint32_t((i / nx) % ny), z0 = 8 * uint32_t(i / (uint64_t(nx) * ny));
        auto leaf = std::make_unique<LeafT>(Coord(int32_t(x0), int32_t(y0), int32_t(z0)), background, false);
        bool constant = true;
        int32_t first = background;
        bool firstOn = false, haveFirst = false;
        for (uint32_t z = z0; z < z0 + 8; ++z)
            for (uint32_t y = y0; y < y0 + 8; ++y)
                for (uint32_t x = x0; x < x0 + 8; ++x) {
                    const bool inside = x < d.w && y < d.h && z < d.d;
                    const int32_t value = inside ? int32_t(v.at(x, y, z)) : background;
                    const bool on = value != background;
                    if (on) leaf->setValueOn(LeafT::coordToOffset(Coord(int32_t(x), int32_t(y), int32_t(z))), value);
                    if (!haveFirst) first = value, firstOn = on, haveFirst = true;
                    constant = constant && value == first && on == firstOn;
                }
        if (constant)
            tiles[i] = {first, firstOn};
        else
            leaves[i] = leaf.release();
    });
    auto acc = grid->getAccessor();
    for (uint64_t i = 0; i < n; ++i) {
        const Coord o(int32_t(8 * (i % nx)), int32_t(8 * ((i / nx) % ny)), int32_t(8 * (i / (uint64_t(nx) * ny))));
        if (leaves[i])
            acc.addLeaf(leaves[i]);
        else if (tiles[i] != std::pair<int32_t, bool>(background, false))
            acc.addTile(1, o, tiles[i].first, tiles[i].second);
    }
    // Collapse constant internal nodes, bottom-up.
    auto collapse = [&](auto* proto, vdb::Index level) {
        using NodeT = std::remove_pointer_t<decltype(proto)>;
        std::vector<const NodeT*> nodes;
        grid->tree().getNodes(nodes);
        for (const NodeT* node : nodes) {
            int32_t value;
            bool state;
            if (exactlyConstant(*node, value, state)) acc.addTile(level, node->origin(), value, state);
        }
    };
    collapse(static_cast<Node1*>(nullptr), 2);
    collapse(static_cast<Node2*>(nullptr), 3);
    return grid;
}

Expected<vdb::Int32Grid::Ptr> gridFromVolume(const VolumeView& v, const VdbWriteOptions& o) {
    const Dims& d = v.dims();
    if (d.w > uint32_t(INT32_MAX) || d.h > uint32_t(INT32_MAX) || d.d > uint32_t(INT32_MAX))
        return Status(ErrorCode::kLimitExceeded, "OpenVDB coordinates are 32-bit signed: dims above 2^31 - 1 do not fit");
    initOpenVdb();
    try {
        // The background: nodata (bit-cast for u32) or 0.
        const int32_t background = int32_t(v.desc().nodata.value_or(0));
        vdb::Int32Grid::Ptr grid = detail::withValueType(v.type(), [&](auto t) { return gridFromVolumeTyped<decltype(t)>(v, background); });
        grid->setName(o.gridName);
        const auto& s = o.voxelSize;
        if (s[0] == s[1] && s[1] == s[2]) {
            grid->setTransform(vdb::math::Transform::createLinearTransform(s[0]));
        } else {
            vdb::math::Mat4d m = vdb::math::Mat4d::identity();
            m.preScale(vdb::math::Vec3d(s[0], s[1], s[2]));
            grid->setTransform(vdb::math::Transform::createLinearTransform(m));
        }
        grid->insertMeta("qs_type", vdb::StringMetadata(attrName(v.type())));
        grid->insertMeta("qs_extent_min", vdb::Vec3IMetadata(vdb::Vec3i(0, 0, 0)));
        grid->insertMeta("qs_extent_max", vdb::Vec3IMetadata(vdb::Vec3i(int32_t(d.w) - 1, int32_t(d.h) - 1, int32_t(d.d) - 1)));
        if (v.desc().nodata) grid->insertMeta("qs_nodata", vdb::Int32Metadata(int32_t(*v.desc().nodata)));
        return grid;
    } catch (const std::exception& e) {
        return vdbError("building an OpenVDB grid", e);
    }
}

Expected<std::vector<uint8_t>> gridBytes(const vdb::GridBase::ConstPtr& grid) {
    try {
        std::ostringstream os(std::ios_base::binary);
        vdb::GridCPtrVec grids{grid};
        vdb::io::Stream(os).write(grids);
        const std::string s = std::move(os).str();
        return std::vector<uint8_t>(s.begin(), s.end());
    } catch (const std::exception& e) {
        return vdbError("writing an OpenVDB stream", e);
    }
}

// --- grid -> volume ------------------------------------------------------------------

VdbGridInfo describe(const vdb::GridBase& g) {
    VdbGridInfo i;
    i.name = g.getName();
    i.valueType = g.valueType();
    i.integer = g.isType<vdb::Int32Grid>() || g.isType<vdb::Int64Grid>();
    i.floating = g.isType<vdb::FloatGrid>() || g.isType<vdb::DoubleGrid>();
    if (auto m = g.getMetadata<vdb::Int64Metadata>(vdb::GridBase::META_FILE_VOXEL_COUNT))
        i.activeVoxels = uint64_t(m->value());
    else if (g.baseTreePtr())
        i.activeVoxels = g.activeVoxelCount();
    return i;
}

std::string gridList(const vdb::GridPtrVec& grids) {
    std::string s;
    for (const auto& g : grids) s += (s.empty() ? "" : ", ") + ("'" + g->getName() + "' (" + g->valueType() + ")");
    return s.empty() ? "none" : s;
}

// The grid to read: by name, else the first integer grid, else the first grid.
Expected<vdb::GridBase::Ptr> selectGrid(const vdb::GridPtrVec& grids, const std::string& name, const std::string& what) {
    if (!name.empty()) {
        for (const auto& g : grids)
            if (g->getName() == name) return g;
        return Status(ErrorCode::kNotFound, what + " has no grid named '" + name + "' (grids: " + gridList(grids) + ")");
    }
    for (const auto& g : grids)
        if (describe(*g).integer) return g;
    if (grids.empty()) return Status(ErrorCode::kNotFound, what + " holds no grids");
    return grids.front();
}

// How the values of a grid become attribute values.
struct ReadPlan {
    VolumeDesc desc;
    Coord origin;
    enum class Kind { kDirect, kBitcast, kQuantize } kind = Kind::kDirect;
    double lo = 0, scale = 0;
    std::optional<uint32_t> inactive;
    std::string mapping;
};

template <typename T>
std::optional<T> meta(const vdb::GridBase& g, const char* name) {
    if (auto m = g.getMetadata<vdb::TypedMetadata<T>>(name)) return m->value();
    return std::nullopt;
}

template <typename GridT>
Expected<ReadPlan> planRead(const GridT& g, const VdbReadOptions& o) {
    using ValueT = typename GridT::ValueType;
    const std::string gname = "grid '" + g.getName() + "'";
    ReadPlan p;
    // Extent.
    CoordBBox box;
    const auto emin = meta<vdb::Vec3i>(g, "qs_extent_min"), emax = meta<vdb::Vec3i>(g, "qs_extent_max");
    if (emin && emax && (*emin)[0] <= (*emax)[0] && (*emin)[1] <= (*emax)[1] && (*emin)[2] <= (*emax)[2])
        box = CoordBBox(Coord(*emin), Coord(*emax));
    else
        box = g.evalActiveVoxelBoundingBox();
    if (box.empty())
        return Status(ErrorCode::kInvalidArgument, gname + " has no active voxels: there is no extent to convert");
    p.origin = box.min();
    const int64_t ext[3] = {int64_t(box.max()[0]) - box.min()[0] + 1, int64_t(box.max()[1]) - box.min()[1] + 1,
                            int64_t(box.max()[2]) - box.min()[2] + 1};
    p.desc.dims = {uint32_t(ext[0]), uint32_t(ext[1]), uint32_t(ext[2])};

    // Value range over active values and the background.
    const ValueT bg = g.background();
    ValueT lo = bg, hi = bg;
    if (g.activeVoxelCount() > 0) {
        const auto mm = vdb::tools::minMax(g.tree());
        lo = std::min(lo, mm.min()), hi = std::max(hi, mm.max());
    }
    std::optional<AttrType> metaType;
    if (auto t = meta<std::string>(g, "qs_type")) {
        auto parsed = parseAttrType(*t);
        if (parsed) metaType = *parsed;
    }
    constexpr bool kFloating = std::is_floating_point_v<ValueT>;
    if (kFloating || o.quantize) {
        p.kind = ReadPlan::Kind::kQuantize;
        if (kFloating && !o.quantize)
            return Status(ErrorCode::kUnsupported, gname + " holds " + g.valueType() +
                                                       " values: they need a quantization to integers (qs convert --quantize)");
        p.desc.type = o.type.value_or(AttrType::kU16);
        const double qlo = o.quantize->fromGrid ? double(lo) : o.quantize->lo;
        const double qhi = o.quantize->fromGrid ? double(hi) : o.quantize->hi;
        const double m = double(attrMaxValue(p.desc.type));
        p.lo = qlo;
        p.scale = qhi > qlo ? m / (qhi - qlo) : 0.0;
        char buf[256];
        std::snprintf(buf, sizeof buf, "v = round((x - %.9g) / (%.9g - %.9g) * %.0f) clamped to [0, %.0f] (%s)", qlo, qhi,
                      qlo, m, m, attrTypeName(p.desc.type).data());
        p.mapping = buf;
    } else if (metaType == AttrType::kU32 && std::is_same_v<ValueT, int32_t>) {
        p.kind = ReadPlan::Kind::kBitcast;
        p.desc.type = AttrType::kU32;
        p.mapping = "int32 bit-cast to u32 (qs_type metadata)";
    } else {
        p.kind = ReadPlan::Kind::kDirect;
        const int64_t ilo = int64_t(lo), ihi = int64_t(hi);
        if (metaType || o.type) {
            p.desc.type = metaType ? *metaType : *o.type;
        } else {
            p.desc.type = ihi <= 0xFF ? AttrType::kU8 : ihi <= 0xFFFF ? AttrType::kU16 : AttrType::kU32;
        }
        if (ilo < 0 || uint64_t(ihi) > attrMaxValue(p.desc.type))
            return Status(ErrorCode::kOutOfRange, gname + " holds values in [" + std::to_string(ilo) + ", " +
                                                      std::to_string(ihi) + "], outside " + attrName(p.desc.type) +
                                                      " [0, " + std::to_string(attrMaxValue(p.desc.type)) +
                                                      "]: quantize them (qs convert --quantize)");
        p.mapping = std::string(g.valueType()) + " values taken as " + attrName(p.desc.type);
    }
    QS_RETURN_IF_ERROR(checkDims(p.desc.dims, p.desc.type));
    if (auto nd = meta<int32_t>(g, "qs_nodata")) {
        const uint32_t v = uint32_t(*nd);
        if (uint64_t(v) <= attrMaxValue(p.desc.type)) p.desc.nodata = v;
    }
    if (o.inactiveValue) {
        if (*o.inactiveValue > attrMaxValue(p.desc.type))
            return Status(ErrorCode::kInvalidArgument, "inactive value " + std::to_string(*o.inactiveValue) +
                                                           " does not fit " + attrName(p.desc.type));
        p.inactive = o.inactiveValue;
        p.mapping += "; inactive voxels -> " + std::to_string(*o.inactiveValue);
    } else {
        p.mapping += "; inactive voxels keep their stored value (background " + std::to_string(bg) + ")";
    }
    return p;
}

// A grid read as z-slabs of its extent.
template <typename GridT>
class VdbSlabSource final : public BoxSource {
public:
    VdbSlabSource(typename GridT::ConstPtr g, ReadPlan p) : mGrid(std::move(g)), mPlan(std::move(p)) {}
    const VolumeDesc& desc() const override { return mPlan.desc; }

    Status read(uint32_t z0, uint32_t nz, void* out) override {
        const Dims& d = mPlan.desc.dims;
        return readBox({0, 0, z0}, {d.w, d.h, nz}, out);
    }

    Status readBox(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& n, void* out) override {
        const Dims& d = mPlan.desc.dims;
        if (uint64_t(lo[0]) + n[0] > d.w || uint64_t(lo[1]) + n[1] > d.h || uint64_t(lo[2]) + n[2] > d.d)
            return {ErrorCode::kOutOfRange, "box beyond grid '" + mGrid->getName() + "'"};
        const size_t a = attrBytes(mPlan.desc.type);
        const uint32_t maxValue = uint32_t(attrMaxValue(mPlan.desc.type));
        std::atomic<bool> failed{false};
        std::mutex m;
        Status error;
        try {
            qs::detail::parallelFor(uint64_t(n[2]) * n[1], 0, [&](uint64_t r) {
                if (failed.load(std::memory_order_relaxed)) return;
                const uint32_t z = lo[2] + uint32_t(r / n[1]), y = lo[1] + uint32_t(r % n[1]);
                auto acc = mGrid->getConstUnsafeAccessor();
                uint8_t* row = static_cast<uint8_t*>(out) + r * n[0] * a;
                for (uint32_t i = 0; i < n[0]; ++i) {
                    const uint32_t x = lo[0] + i;
                    const Coord c(mPlan.origin[0] + int32_t(x), mPlan.origin[1] + int32_t(y), mPlan.origin[2] + int32_t(z));
                    typename GridT::ValueType v;
                    const bool on = acc.probeValue(c, v);
                    uint32_t u = 0;
                    if (!on && mPlan.inactive) {
                        u = *mPlan.inactive;
                    } else if (!map(v, maxValue, u)) {
                        std::lock_guard<std::mutex> lock(m);
                        if (!failed.exchange(true))
                            error = Status(ErrorCode::kOutOfRange, "grid '" + mGrid->getName() + "': value " + std::to_string(v) +
                                                                       " at (" + std::to_string(c[0]) + ", " + std::to_string(c[1]) +
                                                                       ", " + std::to_string(c[2]) + ") does not fit " +
                                                                       attrName(mPlan.desc.type));
                        return;
                    }
                    switch (a) {
                        case 1: row[i] = uint8_t(u); break;
                        case 2: detail::storeLe<uint16_t>(row + 2 * i, uint16_t(u)); break;
                        default: detail::storeLe<uint32_t>(row + 4 * i, u); break;
                    }
                }
            });
        } catch (const std::exception& e) {
            return vdbError("reading grid '" + mGrid->getName() + "'", e);
        }
        return failed ? error : Status::ok();
    }

private:
    bool map(typename GridT::ValueType v, uint32_t maxValue, uint32_t& u) const {
        switch (mPlan.kind) {
            case ReadPlan::Kind::kBitcast: u = uint32_t(int64_t(v)); return true;
            case ReadPlan::Kind::kDirect:
                if (v < 0 || uint64_t(v) > maxValue) return false;
                u = uint32_t(v);
                return true;
            default: {
                const double q = (double(v) - mPlan.lo) * mPlan.scale;
                u = std::isnan(q) ? 0 : uint32_t(std::clamp(std::round(q), 0.0, double(maxValue)));
                return true;
            }
        }
    }

    typename GridT::ConstPtr mGrid;
    ReadPlan mPlan;
};

template <typename Fn>
Expected<std::invoke_result_t<Fn, const vdb::Int32Grid&>> withScalarGrid(const vdb::GridBase::Ptr& g, Fn&& fn) {
    if (auto p = vdb::gridConstPtrCast<vdb::Int32Grid>(g)) return fn(*p);
    if (auto p = vdb::gridConstPtrCast<vdb::Int64Grid>(g)) return fn(*p);
    if (auto p = vdb::gridConstPtrCast<vdb::FloatGrid>(g)) return fn(*p);
    if (auto p = vdb::gridConstPtrCast<vdb::DoubleGrid>(g)) return fn(*p);
    return Status(ErrorCode::kUnsupported, "grid '" + g->getName() + "' is of type " + g->valueType() +
                                               ": only scalar int32, int64, float and double grids can be converted");
}

}  // namespace

Expected<std::vector<VdbGridInfo>> listVdbGrids(const std::string& path) {
    QS_RETURN_IF_ERROR(checkRegularFile(path, "VDB file"));
    initOpenVdb();
    try {
        vdb::io::File f(path);
        f.open(false);
        std::vector<VdbGridInfo> out;
        const vdb::GridPtrVecPtr grids = f.readAllGridMetadata();
        for (const auto& g : *grids) out.push_back(describe(*g));
        return out;
    } catch (const std::exception& e) {
        return vdbError("reading '" + path + "'", e);
    }
}

Expected<std::unique_ptr<SlabSource>> openVdb(const std::string& path, const VdbReadOptions& o, VdbVolumeInfo* info) {
    QS_RETURN_IF_ERROR(checkRegularFile(path, "VDB file"));
    initOpenVdb();
    vdb::GridBase::Ptr grid;
    try {
        vdb::io::File f(path);
        f.open(false);
        vdb::GridPtrVecPtr metas = f.readAllGridMetadata();
        QS_ASSIGN_OR_RETURN(vdb::GridBase::Ptr chosen, selectGrid(*metas, o.grid, "'" + path + "'"));
        // Check the type before reading the tree.
        if (!describe(*chosen).integer && !describe(*chosen).floating)
            return withScalarGrid(chosen, [](const auto&) { return 0; }).status();
        grid = f.readGrid(chosen->getName());
    } catch (const std::exception& e) {
        return vdbError("reading '" + path + "'", e);
    }
    try {
        using Result = Expected<std::unique_ptr<SlabSource>>;
        auto r = withScalarGrid(grid, [&](const auto& g) -> Result {
            using GridT = std::decay_t<decltype(g)>;
            QS_ASSIGN_OR_RETURN(ReadPlan plan, planRead(g, o));
            if (info) {
                info->grid = g.getName();
                info->valueType = g.valueType();
                info->desc = plan.desc;
                info->origin = {plan.origin[0], plan.origin[1], plan.origin[2]};
                const vdb::Vec3d vs = g.voxelSize();
                info->voxelSize = {vs[0], vs[1], vs[2]};
                info->mapping = plan.mapping;
            }
            return std::unique_ptr<SlabSource>(
                new VdbSlabSource<GridT>(vdb::gridConstPtrCast<GridT>(grid), std::move(plan)));
        });
        if (!r) return r.status();
        return std::move(*r);
    } catch (const std::exception& e) {
        return vdbError("reading '" + path + "'", e);
    }
}

Status writeVdb(const std::string& path, const VolumeView& volume, const VdbWriteOptions& o, VdbWriteInfo* info) {
    QS_RETURN_IF_ERROR(checkDims(volume.dims(), volume.type()));
    QS_ASSIGN_OR_RETURN(vdb::Int32Grid::Ptr grid, gridFromVolume(volume, o));
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, gridBytes(grid));
    QS_RETURN_IF_ERROR(writeFileAtomic(path, bytes).withContext("writing '" + path + "': "));
    if (info) {
        info->activeVoxels = grid->activeVoxelCount();
        info->background = grid->background();
        info->memoryBytes = grid->memUsage();
        info->fileBytes = bytes.size();
    }
    return Status::ok();
}

namespace detail {

namespace {

class OpenVdbRepresentation final : public Representation {
public:
    explicit OpenVdbRepresentation(const RepresentationOptions& o) : Representation("openvdb", o) {}

    uint64_t memoryBytes() const override { return mGrid ? uint64_t(mGrid->memUsage()) : 0; }
    Expected<std::vector<uint8_t>> serialize() const override {
        if (!mGrid) return Status(ErrorCode::kInvalidArgument, "openvdb: no grid");
        return gridBytes(mGrid);
    }
    bool supportsRandomAccess() const override { return true; }
    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override {
        return uint32_t(mGrid->tree().getValue(Coord(mOrigin[0] + int32_t(x), mOrigin[1] + int32_t(y), mOrigin[2] + int32_t(z))));
    }

protected:
    Status doBuild(const VolumeView& v) override {
        QS_ASSIGN_OR_RETURN(vdb::Int32Grid::Ptr g, gridFromVolume(v, {}));
        mGrid = g;
        mOrigin = Coord(0, 0, 0);
        return Status::ok();
    }

    Status doLoad(std::span<const uint8_t> bytes, VolumeDesc& desc) override {
        initOpenVdb();
        try {
            SpanBuf buf(bytes);
            std::istream is(&buf);
            vdb::io::Stream s(is, false);
            vdb::GridPtrVecPtr grids = s.getGrids();
            // OpenVDB does not check its reads: a stream cut short leaves the istream failed.
            const std::streamoff end = is.fail() ? -1 : std::streamoff(is.tellg());
            if (end != std::streamoff(bytes.size()))
                return {ErrorCode::kTruncated, "OpenVDB stream of " + std::to_string(bytes.size()) +
                                                   " bytes ends early or has trailing bytes"};
            if (!grids) return {ErrorCode::kCorrupt, "OpenVDB stream without grids"};
            QS_ASSIGN_OR_RETURN(vdb::GridBase::Ptr g, selectGrid(*grids, "", "the OpenVDB stream"));
            auto grid = vdb::gridPtrCast<vdb::Int32Grid>(g);
            if (!grid)
                return {ErrorCode::kUnsupported, "the openvdb representation holds an Int32Grid; grid '" + g->getName() +
                                                     "' is " + g->valueType() + " (convert it with qs convert)"};
            QS_ASSIGN_OR_RETURN(ReadPlan plan, planRead(*grid, VdbReadOptions{}));
            mGrid = grid;
            mOrigin = plan.origin;
            desc = plan.desc;
            return Status::ok();
        } catch (const std::exception& e) {
            return vdbError("reading an OpenVDB stream", e);
        }
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        try {
            detail::withValueType(desc().type, [&](auto t) {
                using T = decltype(t);
                const CoordBBox bbox(Coord(mOrigin[0] + int32_t(box.x0), mOrigin[1] + int32_t(box.y0), mOrigin[2] + int32_t(box.z0)),
                                     Coord(mOrigin[0] + int32_t(box.x1) - 1, mOrigin[1] + int32_t(box.y1) - 1,
                                           mOrigin[2] + int32_t(box.z1) - 1));
                vdb::tools::Dense<T, vdb::tools::LayoutXYZ> dense(bbox, static_cast<T*>(out));
                vdb::tools::copyToDense(*mGrid, dense);
            });
        } catch (const std::exception& e) {
            return vdbError("decoding an OpenVDB grid", e);
        }
        return Status::ok();
    }

private:
    vdb::Int32Grid::Ptr mGrid;
    Coord mOrigin{0, 0, 0};
};

}  // namespace

std::unique_ptr<Representation> makeOpenVdbRepresentation(const RepresentationOptions& options) {
    return std::make_unique<OpenVdbRepresentation>(options);
}

}  // namespace detail

}  // namespace qs::convert
