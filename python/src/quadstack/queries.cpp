// quadstack._core: the queries of a Core, each loop over points with the GIL released:
// sampling in voxel, world and lon/lat frames, coordinate conversion, box decoding,
// columns, boreholes and surfaces.
#include "bindings.h"

namespace qspy {

namespace {

qs::SurfaceSide parseSide(const std::string& s) {
    static constexpr Named<qs::SurfaceSide> kNames[] = {{"top", qs::SurfaceSide::kTop},
                                                        {"bottom", qs::SurfaceSide::kBottom}};
    return parseNamed(s, kNames, "which");
}

qs::Occurrence parseOccurrence(const std::string& s) {
    static constexpr Named<qs::Occurrence> kNames[] = {{"envelope", qs::Occurrence::kEnvelope},
                                                       {"upper", qs::Occurrence::kUppermost},
                                                       {"lower", qs::Occurrence::kLowermost}};
    return parseNamed(s, kNames, "occurrence");
}
// --- queries --------------------------------------------------------------------------

constexpr const char* kValuesOut = "a C-contiguous 1D array";

void checkOut(const ValuesOut& out, uint64_t n, qs::AttrType type) {
    if (out.shape(0) != n || attrTypeOf(out, "the output") != type)
        fail(qs::ErrorCode::kInvalidArgument, "the output must be a " + std::string(dtypeName(type)) + " array of " +
                                                  std::to_string(n) + " values");
}

[[noreturn]] void failOutside(uint64_t i, const std::string& point, const std::string& where, const qs::Dims& d) {
    fail(qs::ErrorCode::kOutOfRange, "point " + std::to_string(i) + " " + point + " is outside the volume" + where +
                                         " (the volume is " + dimsText(d) + " voxels; pass outside=VALUE to fill such points)");
}

void sampleVoxel(const Core& c, const IndexPoints& pts, const Output<ValuesOut>& outArg, std::optional<uint32_t> outside,
                 unsigned threads) {
    const ValuesOut out = outArg.get("out", kValuesOut);
    const uint64_t n = pts.shape(0);
    checkOut(out, n, c.q.type());
    const int64_t* p = pts.data();
    const qs::Dims d = c.q.dims();
    const ValueWriter write{out.data(), c.q.type()};
    FirstIndex bad;
    {
        nb::gil_scoped_release release;
        forChunks(n, threads, [&](uint64_t b, uint64_t e) {
            for (uint64_t i = b; i < e; ++i) {
                const int64_t x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
                if (uint64_t(x) < d.w && uint64_t(y) < d.h && uint64_t(z) < d.d)
                    write(i, c.q.sampleUnchecked(uint32_t(x), uint32_t(y), uint32_t(z)));
                else if (outside)
                    write(i, *outside);
                else
                    bad.record(i);
            }
        });
    }
    if (bad.any()) {
        const uint64_t i = bad.value;
        failOutside(i, "(" + std::to_string(p[3 * i]) + ", " + std::to_string(p[3 * i + 1]) + ", " + std::to_string(p[3 * i + 2]) + ")",
                    "", d);
    }
}

// Samples CRS points (after toCrs, which maps a point of the input frame to the CRS and
// may fail for it) through the georeference.
template <typename ToCrs>
void sampleThroughGeoref(const Core& c, const Points& pts, ValuesOut out, std::optional<uint32_t> outside,
                         unsigned threads, bool perThreadRanges, const char* frame, ToCrs&& makeToCrs) {
    const uint64_t n = pts.shape(0);
    checkOut(out, n, c.q.type());
    const qs::Georeference g = c.georef();  // a copy: the GIL is released below
    const InverseAffine toVoxel(g);
    const double* p = pts.data();
    const qs::Dims d = c.q.dims();
    const ValueWriter write{out.data(), c.q.type()};
    FirstIndex bad;
    std::vector<qs::Status> errors;
    {
        nb::gil_scoped_release release;
        auto run = [&](uint64_t b, uint64_t e, auto& toCrs) {
            for (uint64_t i = b; i < e; ++i) {
                uint32_t ijk[3];
                qs::Vec3 crs;
                if (toCrs(&p[3 * i], crs) && voxelOf(toVoxel(crs), d, ijk))
                    write(i, c.q.sampleUnchecked(ijk[0], ijk[1], ijk[2]));
                else if (outside)
                    write(i, *outside);
                else
                    bad.record(i);
            }
        };
        if (perThreadRanges) {
            // One converter per worker (a GeoTransform is not shared between threads).
            const unsigned t = unsigned(std::min<uint64_t>(qs::detail::resolveThreads(threads), std::max<uint64_t>(1, n / 4096)));
            errors.resize(t);
            qs::detail::parallelFor(t, t, [&](uint64_t k) {
                auto toCrs = makeToCrs(errors[k]);
                if (!errors[k].isOk()) return;
                run(n * k / t, n * (k + 1) / t, toCrs);
            });
        } else {
            qs::Status unused;
            auto toCrs = makeToCrs(unused);
            forChunks(n, threads, [&](uint64_t b, uint64_t e) { run(b, e, toCrs); });
        }
    }
    for (const qs::Status& s : errors) check(s);
    if (bad.any()) failOutside(bad.value, pointText(&p[3 * bad.value]), std::string(" (") + frame + " coordinates)", d);
}

void sampleWorld(const Core& c, const Points& pts, const Output<ValuesOut>& out, std::optional<uint32_t> outside,
                 unsigned threads) {
    sampleThroughGeoref(c, pts, out.get("out", kValuesOut), outside, threads, false, "CRS", [](qs::Status&) {
        return [](const double* p, qs::Vec3& crs) {
            crs = {p[0], p[1], p[2]};
            return true;
        };
    });
}

void sampleLonLat(const Core& c, const Points& pts, const Output<ValuesOut>& outArg, std::optional<uint32_t> outside,
                  unsigned threads) {
    const ValuesOut out = outArg.get("out", kValuesOut);
    const qs::Georeference g = c.georef();
    check(qs::GeoTransform::create(g).status());  // a CRS that cannot convert fails before any work
    sampleThroughGeoref(c, pts, out, outside, threads, true, "lon/lat", [&g](qs::Status& status) {
        auto t = std::make_shared<std::optional<qs::GeoTransform>>();
        auto e = qs::GeoTransform::create(g);
        if (e.hasValue())
            t->emplace(std::move(e).value());
        else
            status = e.status();
        return [t](const double* p, qs::Vec3& crs) {
            auto r = (*t)->fromGeographic({p[0], p[1], p[2]});
            if (!r.hasValue()) return false;
            crs = *r;
            return true;
        };
    });
}

// Converts (N, 3) points between lon/lat and the CRS; toCrs picks the direction.
void convertLonLat(const Core& c, const Points& pts, const Output<PointsOut>& outArg, bool toCrs) {
    const PointsOut out = outArg.get("out", "a C-contiguous float64 array of shape (n, 3)");
    const uint64_t n = pts.shape(0);
    if (out.shape(0) != n) fail(qs::ErrorCode::kInvalidArgument, "the output must have as many points as the input");
    const qs::Georeference g = c.georef();
    const double* p = pts.data();
    double* o = out.data();
    nb::gil_scoped_release release;
    const qs::GeoTransform t = unwrap(qs::GeoTransform::create(g));
    for (uint64_t i = 0; i < n; ++i) {
        if (toCrs) {
            const qs::Vec3 v = unwrap(t.fromGeographic({p[3 * i], p[3 * i + 1], p[3 * i + 2]}));
            std::copy(v.begin(), v.end(), o + 3 * i);
        } else {
            const qs::GeoPoint v = unwrap(t.toGeographic({p[3 * i], p[3 * i + 1], p[3 * i + 2]}));
            o[3 * i] = v.lon, o[3 * i + 1] = v.lat, o[3 * i + 2] = v.height;
        }
    }
}

void decodeBoxInto(const Core& c, std::array<uint32_t, 3> lo, std::array<uint32_t, 3> hi, const Output<VolumeOut>& outArg,
                   unsigned threads) {
    const VolumeOut out = outArg.get("out", "a C-contiguous 3D array");
    const qs::Dims d = c.q.dims();
    const uint32_t dim[3] = {d.w, d.h, d.d};
    for (int a = 0; a < 3; ++a)
        if (lo[a] >= hi[a] || hi[a] > dim[a])
            fail(qs::ErrorCode::kOutOfRange, "box [" + std::to_string(lo[0]) + ", " + std::to_string(hi[0]) + ") x [" +
                                                 std::to_string(lo[1]) + ", " + std::to_string(hi[1]) + ") x [" +
                                                 std::to_string(lo[2]) + ", " + std::to_string(hi[2]) +
                                                 ") is empty or outside the volume (" + dimsText(d) + ")");
    const qs::Box box{lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
    if (out.shape(0) != box.dims().d || out.shape(1) != box.dims().h || out.shape(2) != box.dims().w ||
        attrTypeOf(out, "the output") != c.q.type())
        fail(qs::ErrorCode::kInvalidArgument, "the output must be a C-contiguous " + std::string(dtypeName(c.q.type())) +
                                                  " array of shape (" + std::to_string(box.dims().d) + ", " +
                                                  std::to_string(box.dims().h) + ", " + std::to_string(box.dims().w) + ")");
    void* data = out.data();
    const size_t bytes = out.nbytes();
    nb::gil_scoped_release release;
    check(c.q.decodeBoxInto(box, data, bytes, threads));
}

// Runs of column (x, y), bottom-up: (values, bottoms, tops) in voxel heights.
std::tuple<U32Array, U32Array, U32Array> column(const Core& c, uint32_t x, uint32_t y) {
    std::vector<qs::ColumnRun> runs;
    check(c.q.column(x, y, runs));
    std::vector<uint32_t> v, b, t;
    for (const qs::ColumnRun& r : runs) v.push_back(r.value), b.push_back(r.bottom), t.push_back(r.top);
    const size_t n = runs.size();
    return {vectorToNumpy(std::move(v), {n}), vectorToNumpy(std::move(b), {n}), vectorToNumpy(std::move(t), {n})};
}

// The column under CRS point (x, y), top-down: (values, tops, bottoms, thicknesses, (i, j)).
std::tuple<U32Array, F64Array, F64Array, F64Array, std::array<uint32_t, 2>> borehole(const Core& c, double x, double y) {
    std::array<uint32_t, 2> ij{};
    const std::vector<qs::WorldInterval> runs = unwrap(qs::boreholeAt(c.q, x, y, &ij));
    std::vector<uint32_t> v;
    std::vector<double> t, b, th;
    for (const qs::WorldInterval& r : runs) v.push_back(r.value), t.push_back(r.top), b.push_back(r.bottom), th.push_back(r.thickness);
    const size_t n = runs.size();
    return {vectorToNumpy(std::move(v), {n}), vectorToNumpy(std::move(t), {n}), vectorToNumpy(std::move(b), {n}),
            vectorToNumpy(std::move(th), {n}), ij};
}

F64Array surface(const Core& c, uint32_t value, const std::string& which, const std::string& occurrence, bool world) {
    const qs::SurfaceSide side = parseSide(which);
    const qs::Occurrence occ = parseOccurrence(occurrence);
    std::optional<qs::Georeference> georef;
    if (world) georef = c.georef();  // a copy: the GIL is released below
    qs::SurfaceGrid g;
    {
        nb::gil_scoped_release release;
        const qs::UnitExtent extent = unwrap(qs::unitExtent(c.q, value, occ));
        g = unwrap(qs::surfaceGrid(extent, side, georef ? &*georef : nullptr));
    }
    return vectorToNumpy(std::move(g.z), {g.height, g.width});
}
}  // namespace

void bindQueries(nb::class_<Core>& core) {
    core.def("sample_voxel", &sampleVoxel, "points"_a, "out"_a, "outside"_a = nb::none(), "threads"_a = 0)
        .def("sample_world", &sampleWorld, "points"_a, "out"_a, "outside"_a = nb::none(), "threads"_a = 0)
        .def("sample_lonlat", &sampleLonLat, "points"_a, "out"_a, "outside"_a = nb::none(), "threads"_a = 0)
        .def("lonlat_to_crs",
             [](const Core& c, const Points& p, const Output<PointsOut>& out) { convertLonLat(c, p, out, true); }, "points"_a, "out"_a)
        .def("crs_to_lonlat",
             [](const Core& c, const Points& p, const Output<PointsOut>& out) { convertLonLat(c, p, out, false); }, "points"_a, "out"_a)
        .def("decode_box_into", &decodeBoxInto, "lo"_a, "hi"_a, "out"_a, "threads"_a = 0,
             "Decodes voxels [lo, hi) ((x, y, z) each) into a C-contiguous (z, y, x) array.")
        .def("column", &column, "x"_a, "y"_a, "Runs of column (x, y) bottom-up: (values, bottoms, tops).")
        .def("borehole", &borehole, "x"_a, "y"_a,
             "The column under CRS point (x, y), top-down: (values, tops, bottoms, thicknesses, (i, j)).");
}

void bindSurface(nb::class_<Core>& core) {
    core.def("surface", &surface, "value"_a, "which"_a = "top", "occurrence"_a = "envelope", "world"_a = false,
             "(h, w) float64 grid of the top or bottom of a unit; NaN where absent.");
}

}  // namespace qspy
