// QuadStack — Python bindings: the compiled half of the `quadstack` package
// (module quadstack._core, nanobind over libqs).
//
// This module owns the QuadStack objects and runs every loop over voxels or points with
// the GIL released; libqs errors (qs::Status) become the package's exception classes
// (quadstack/_errors.py) with the library's message and numbered code. Axis orders,
// slicing, dtype checks and the optional pandas / xarray conversions are done by the
// Python half (quadstack/_api.py), which allocates output arrays with numpy so that the
// functions here only fill them: no array is copied on its way in or out.
//
// Frames (as in qs/geo.h): voxel points are (x, y, z) voxel indices, z up; world points
// are (X, Y, Z) in the georeference's CRS; lon/lat points are (longitude, latitude,
// height) in WGS84 degrees and the CRS's vertical. A continuous point lies in the voxel
// whose unit cube contains it (floor of its voxel coordinates).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/map.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "qs/detail/parallel.h"
#include "qs/qs.h"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

// --- errors -------------------------------------------------------------------------

// A libqs error on its way to Python; the translator below raises the exception class
// of its code.
struct StatusError : std::exception {
    qs::Status status;
    explicit StatusError(qs::Status s) : status(std::move(s)) {}
    const char* what() const noexcept override { return status.message().c_str(); }
};

[[noreturn]] void fail(qs::ErrorCode code, std::string message) { throw StatusError(qs::Status(code, std::move(message))); }

void check(const qs::Status& s) {
    if (!s.isOk()) throw StatusError(s);
}

template <typename T>
T unwrap(qs::Expected<T> e) {
    if (!e.hasValue()) throw StatusError(e.status());
    return std::move(e).value();
}

void translateStatusError(const std::exception_ptr& p, void*) {
    try {
        std::rethrow_exception(p);
    } catch (const StatusError& e) {
        try {
            nb::object exc = nb::module_::import_("quadstack._errors")
                                 .attr("from_code")(int(e.status.code()), e.status.message());
            PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(exc.ptr())), exc.ptr());
        } catch (nb::python_error& pe) {
            pe.restore();
        }
    }
}

// --- arrays ---------------------------------------------------------------------------

using Points = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using IndexPoints = nb::ndarray<const int64_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using PointsOut = nb::ndarray<double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using VolumeIn = nb::ndarray<nb::ro, nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using VolumeOut = nb::ndarray<nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using ValuesOut = nb::ndarray<nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Matrix = nb::ndarray<const double, nb::shape<4, 4>, nb::c_contig, nb::device::cpu>;

const char* dtypeName(qs::AttrType t) {
    return t == qs::AttrType::kU8 ? "uint8" : t == qs::AttrType::kU16 ? "uint16" : "uint32";
}

// The attribute type of an unsigned integer array, or an error naming what it holds.
template <typename Array>
qs::AttrType attrTypeOf(const Array& a, const char* what) {
    const nb::dlpack::dtype t = a.dtype();
    if (t.code == uint8_t(nb::dlpack::dtype_code::UInt) && t.lanes == 1) {
        if (t.bits == 8) return qs::AttrType::kU8;
        if (t.bits == 16) return qs::AttrType::kU16;
        if (t.bits == 32) return qs::AttrType::kU32;
    }
    fail(qs::ErrorCode::kInvalidArgument, std::string(what) + " must hold uint8, uint16 or uint32 values");
}

// A numpy array that owns a moved-in vector (no copy).
template <typename T>
nb::ndarray<nb::numpy, T> vectorToNumpy(std::vector<T>&& v, std::initializer_list<size_t> shape) {
    auto* heap = new std::vector<T>(std::move(v));
    nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::ndarray<nb::numpy, T>(heap->data(), shape, owner);
}

// Writes values of one attribute type into an output array, index by index.
struct ValueWriter {
    void* data;
    qs::AttrType type;
    void operator()(uint64_t i, uint32_t v) const {
        switch (type) {
            case qs::AttrType::kU8: static_cast<uint8_t*>(data)[i] = uint8_t(v); break;
            case qs::AttrType::kU16: static_cast<uint16_t*>(data)[i] = uint16_t(v); break;
            default: static_cast<uint32_t*>(data)[i] = v; break;
        }
    }
};

// Calls fn(begin, end) over [0, n) in chunks spread over `threads` workers (0: all cores).
template <typename Fn>
void forChunks(uint64_t n, unsigned threads, Fn&& fn) {
    constexpr uint64_t kChunk = uint64_t(1) << 14;
    const uint64_t chunks = (n + kChunk - 1) / kChunk;
    qs::detail::parallelFor(chunks, threads, [&](uint64_t c) { fn(c * kChunk, std::min(n, (c + 1) * kChunk)); });
}

// Smallest point index recorded by concurrent workers (UINT64_MAX: none).
struct FirstIndex {
    std::atomic<uint64_t> value{UINT64_MAX};
    void record(uint64_t i) {
        uint64_t cur = value.load(std::memory_order_relaxed);
        while (i < cur && !value.compare_exchange_weak(cur, i, std::memory_order_relaxed)) {
        }
    }
    bool any() const { return value.load() != UINT64_MAX; }
};

std::string pointText(const double* p) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "(%.17g, %.17g, %.17g)", p[0], p[1], p[2]);
    return buf;
}

std::string dimsText(const qs::Dims& d) {
    return std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d);
}

// The inverse of a georeference's affine map, applied with the same arithmetic as
// qs::crsToVoxel: v = A^-1 · (p − t). Its columns are crsToVoxel(t + e_i), which is exact
// because t + e_i − t == e_i for every coordinate below 2^52.
struct InverseAffine {
    std::array<double, 3> t{};
    std::array<double, 9> inv{};

    explicit InverseAffine(const qs::Georeference& g) {
        const auto& m = g.voxelToCrs;
        t = {m[3], m[7], m[11]};
        for (int c = 0; c < 3; ++c) {
            qs::Vec3 p = {t[0], t[1], t[2]};
            p[c] += 1.0;
            const qs::Vec3 v = unwrap(qs::crsToVoxel(g, p));  // kInvalidArgument: singular / not affine
            for (int r = 0; r < 3; ++r) inv[3 * r + c] = v[r];
        }
    }
    qs::Vec3 operator()(const qs::Vec3& p) const {
        const double x = p[0] - t[0], y = p[1] - t[1], z = p[2] - t[2];
        return {inv[0] * x + inv[1] * y + inv[2] * z, inv[3] * x + inv[4] * y + inv[5] * z,
                inv[6] * x + inv[7] * y + inv[8] * z};
    }
};

// The voxel containing continuous voxel point v, or false when it is outside (or NaN).
bool voxelOf(const qs::Vec3& v, const qs::Dims& d, uint32_t (&ijk)[3]) {
    const double fx = std::floor(v[0]), fy = std::floor(v[1]), fz = std::floor(v[2]);
    if (!(fx >= 0 && fy >= 0 && fz >= 0 && fx < d.w && fy < d.h && fz < d.d)) return false;
    ijk[0] = uint32_t(fx), ijk[1] = uint32_t(fy), ijk[2] = uint32_t(fz);
    return true;
}

qs::SurfaceSide parseSide(const std::string& s) {
    if (s == "top") return qs::SurfaceSide::kTop;
    if (s == "bottom") return qs::SurfaceSide::kBottom;
    fail(qs::ErrorCode::kInvalidArgument, "which must be 'top' or 'bottom' (got '" + s + "')");
}

qs::Occurrence parseOccurrence(const std::string& s) {
    if (s == "envelope") return qs::Occurrence::kEnvelope;
    if (s == "upper") return qs::Occurrence::kUppermost;
    if (s == "lower") return qs::Occurrence::kLowermost;
    fail(qs::ErrorCode::kInvalidArgument, "occurrence must be 'envelope', 'upper' or 'lower' (got '" + s + "')");
}

qs::VerticalAxis parseVertical(const std::string& s) {
    if (s == "up") return qs::VerticalAxis::kUp;
    if (s == "down") return qs::VerticalAxis::kDown;
    fail(qs::ErrorCode::kInvalidArgument, "vertical must be 'up' (elevation) or 'down' (depth), got '" + s + "'");
}

const char* verticalName(qs::VerticalAxis v) { return v == qs::VerticalAxis::kDown ? "down" : "up"; }

// --- the QuadStack object -------------------------------------------------------------

// A QuadStack and, when it was built in this process, the statistics of its build.
// A renderer over a snapshot of a QuadStack's sections (render() runs without the GIL,
// while another thread may change the Core's attribute table or georeference).
struct RenderCache {
    qs::QuadStack snapshot;
    std::optional<qs::QuadStackRenderer> renderer;
};

struct Core {
    qs::QuadStack q;
    std::optional<qs::BuildStats> built;
    // Made on the first render() (it may build mipmaps); replaced when the sections change.
    std::shared_ptr<const RenderCache> render;

    const qs::Georeference& georef() const {
        if (!q.georef())
            fail(qs::ErrorCode::kInvalidArgument,
                 "the QuadStack has no georeference (set qs.georef, e.g. quadstack.Georeference.from_origin_spacing)");
        return *q.georef();
    }
};

struct BuildArgs {
    std::string codec = "auto";
    uint32_t blockSize = 0;
    uint32_t maxError = 0, minThickness = 0, attrTolerance = 0;
    bool merge = true, absorbPinchOuts = true;
    std::optional<uint32_t> nodata;
    bool mipmaps = true;
    uint32_t mipFirstLevel = qs::MipmapOptions{}.firstLevel;
    unsigned threads = 0;
};

qs::BuildOptions buildOptions(const BuildArgs& a) {
    qs::BuildOptions o;
    o.threads = a.threads;
    o.merge = a.merge;
    o.absorbPinchOuts = a.absorbPinchOuts;
    if (a.codec == "raw")
        o.heightfields.codec = qs::CodecChoice::kRaw;
    else if (a.codec == "block")
        o.heightfields.codec = qs::CodecChoice::kBlock;
    else if (a.codec != "auto")
        fail(qs::ErrorCode::kInvalidArgument, "codec must be 'auto', 'raw' or 'block' (got '" + a.codec + "')");
    if (a.blockSize != 0 && a.blockSize != 4 && a.blockSize != 8 && a.blockSize != 16)
        fail(qs::ErrorCode::kInvalidArgument, "block_size must be 4, 8 or 16 (got " + std::to_string(a.blockSize) + ")");
    if (a.blockSize && a.codec == "raw")
        fail(qs::ErrorCode::kInvalidArgument, "block_size applies to the block codec, not to codec='raw'");
    if (a.mipFirstLevel > 32) fail(qs::ErrorCode::kInvalidArgument, "mip_first_level must be at most 32");
    o.heightfields.blockSize = a.blockSize;
    o.lossy.maxError = a.maxError;
    o.lossy.minThickness = a.minThickness;
    o.lossy.attrTolerance = a.attrTolerance;
    return o;
}

// Builds from a C-contiguous (d, h, w) array: x fastest, as libqs stores volumes, so the
// array's buffer is the volume (no copy).
Core build(const VolumeIn& a, const BuildArgs& args) {
    const qs::AttrType type = attrTypeOf(a, "the array");
    for (size_t i = 0; i < 3; ++i)
        if (a.shape(i) == 0 || a.shape(i) > UINT32_MAX)
            fail(qs::ErrorCode::kInvalidArgument, "every axis of the array must have 1 to 2^32-1 elements (got shape (" +
                                                      std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) +
                                                      ", " + std::to_string(a.shape(2)) + "))");
    qs::VolumeDesc desc{{uint32_t(a.shape(2)), uint32_t(a.shape(1)), uint32_t(a.shape(0))}, type, args.nodata};
    check(qs::checkDims(desc.dims, type));
    if (args.nodata && *args.nodata > qs::attrMaxValue(type))
        fail(qs::ErrorCode::kInvalidArgument, "nodata " + std::to_string(*args.nodata) + " does not fit " + dtypeName(type));
    const qs::BuildOptions options = buildOptions(args);
    Core c;
    {
        nb::gil_scoped_release release;
        qs::BuildStats st;
        c.q = unwrap(qs::buildQuadStack(qs::VolumeView(a.data(), desc), options, &st));
        if (args.mipmaps) {
            qs::MipmapOptions mo;
            mo.firstLevel = args.mipFirstLevel;
            mo.threads = args.threads;
            c.q.setMipmaps(unwrap(qs::buildMipmaps(c.q, mo)));
            st.mipmapBytes = c.q.sections().mipmaps.size();
        }
        c.built = st;
    }
    return c;
}

Core openFile(const std::string& path, bool verify, bool checkInvariant) {
    qs::ReadOptions o;
    o.verifyChecksums = verify;
    o.checkInvariant = checkInvariant;
    Core c;
    nb::gil_scoped_release release;
    c.q = unwrap(qs::readFile(path, o));
    return c;
}

Core fromBytes(nb::bytes data, bool verify, bool checkInvariant) {
    qs::ReadOptions o;
    o.verifyChecksums = verify;
    o.checkInvariant = checkInvariant;
    const auto* p = static_cast<const uint8_t*>(data.data());
    Core c;
    nb::gil_scoped_release release;
    c.q = unwrap(qs::readMemory(std::span<const uint8_t>(p, data.size()), o));  // copies the bytes
    return c;
}

nb::dict statsDict(const qs::BuildStats& st) {
    // Keys as in `qs info --json` ("structure").
    nb::dict codecs, lossy, bytes, matching, seconds, d;
    codecs["constant"] = st.codecCount[1];
    codecs["raw16"] = st.codecCount[2];
    codecs["raw32"] = st.codecCount[3];
    codecs["block"] = st.codecCount[4];
    codecs["block_4"] = st.blockSizeCount[2];
    codecs["block_8"] = st.blockSizeCount[3];
    codecs["block_16"] = st.blockSizeCount[4];
    const qs::LossyReport& l = st.lossy;
    lossy["lossy"] = l.lossy;
    lossy["changed_voxels"] = l.changedVoxels;
    lossy["changed_fraction"] = l.changedFraction;
    lossy["max_voxel_error"] = l.maxVoxelError;
    lossy["mean_voxel_error"] = l.meanVoxelError;
    lossy["unmatched_voxels"] = l.unmatchedVoxels;
    lossy["max_height_error"] = l.maxHeightError;
    lossy["mean_height_error"] = l.meanHeightError;
    lossy["max_value_error"] = l.maxValueError;
    lossy["rmse"] = l.rmse;
    lossy["psnr"] = std::isinf(l.psnr) ? nb::none() : nb::cast(l.psnr);
    lossy["runs_before"] = l.runsBefore;
    lossy["runs_after"] = l.runsAfter;
    lossy["folded_runs"] = l.foldedRuns;
    lossy["values_before"] = l.valuesBefore;
    lossy["values_after"] = l.valuesAfter;
    bytes["tree"] = st.treeBytes;
    bytes["gstacks"] = st.gstackBytes;
    bytes["heightfield_directory"] = st.heightfieldDirBytes;
    bytes["heightfield_data"] = st.heightfieldDataBytes;
    bytes["palette"] = st.paletteBytes;
    bytes["total"] = st.totalBytes;
    matching["exact"] = st.mergesExact;
    matching["heuristic"] = st.mergesHeuristic;
    matching["without_match"] = st.mergesWithoutMatch;
    matching["moved_up"] = st.matchedIntervals;
    matching["absorbed"] = st.absorbedGaps;
    seconds["total"] = st.secondsTotal;
    seconds["sbr"] = st.secondsSbr;
    seconds["lossy"] = st.secondsLossy;
    seconds["sequences"] = st.secondsSequences;
    seconds["tree"] = st.secondsTree;
    seconds["encode"] = st.secondsEncode;
    d["columns"] = st.columns;
    d["voxels"] = st.voxels;
    d["sbr_runs"] = st.sbrRuns;
    d["max_runs_per_column"] = st.maxRunsPerColumn;
    d["distinct_sequences"] = st.distinctSequences;
    d["nodes"] = st.nodes;
    d["leaves"] = st.leaves;
    d["empty_nodes"] = st.emptyNodes;
    d["depth"] = st.depth;
    d["intervals"] = st.intervals;
    d["terminal_intervals"] = st.terminalIntervals;
    d["wildcard_intervals"] = st.wildcardIntervals;
    d["heightfields"] = st.heightfields;
    d["inline_tops"] = st.inlineTops;
    d["heightfield_samples"] = st.heightfieldSamples;
    d["raw_heightfield_bytes"] = st.rawHeightfieldBytes;
    d["palette_size"] = st.paletteSize;
    d["codecs"] = codecs;
    d["mipmap_bytes"] = st.mipmapBytes;
    d["lossy"] = lossy;
    d["bytes"] = bytes;
    d["bpv"] = st.bitsPerVoxel();
    d["matching"] = matching;
    d["seconds"] = seconds;
    d["peak_memory_bytes"] = st.peakMemoryBytes;
    d["threads"] = st.threads;
    return d;
}

nb::dict stats(const Core& c) {
    if (c.built) return statsDict(*c.built);
    qs::BuildStats st = qs::summarize(c.q);
    st.mipmapBytes = c.q.sections().mipmaps.size();
    return statsDict(st);
}

// --- queries --------------------------------------------------------------------------

void checkOut(const ValuesOut& out, uint64_t n, qs::AttrType type) {
    if (out.shape(0) != n || attrTypeOf(out, "the output") != type)
        fail(qs::ErrorCode::kInvalidArgument, "the output must be a " + std::string(dtypeName(type)) + " array of " +
                                                  std::to_string(n) + " values");
}

[[noreturn]] void failOutside(uint64_t i, const std::string& point, const std::string& where, const qs::Dims& d) {
    fail(qs::ErrorCode::kOutOfRange, "point " + std::to_string(i) + " " + point + " is outside the volume" + where +
                                         " (the volume is " + dimsText(d) + " voxels; pass outside=VALUE to fill such points)");
}

void sampleVoxel(const Core& c, const IndexPoints& pts, ValuesOut out, std::optional<uint32_t> outside, unsigned threads) {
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

void sampleWorld(const Core& c, const Points& pts, ValuesOut out, std::optional<uint32_t> outside, unsigned threads) {
    sampleThroughGeoref(c, pts, out, outside, threads, false, "CRS", [](qs::Status&) {
        return [](const double* p, qs::Vec3& crs) {
            crs = {p[0], p[1], p[2]};
            return true;
        };
    });
}

void sampleLonLat(const Core& c, const Points& pts, ValuesOut out, std::optional<uint32_t> outside, unsigned threads) {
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
void convertLonLat(const Core& c, const Points& pts, PointsOut out, bool toCrs) {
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

void decodeBoxInto(const Core& c, std::array<uint32_t, 3> lo, std::array<uint32_t, 3> hi, VolumeOut out,
                   unsigned threads) {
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

using U32Array = nb::ndarray<nb::numpy, uint32_t>;
using F64Array = nb::ndarray<nb::numpy, double>;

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

// --- rendering (qs/render.h) -------------------------------------------------------------

using F32Array = nb::ndarray<nb::numpy, float>;

struct RenderArgs {
    uint32_t width = 1280, height = 720;
    std::optional<uint32_t> view;
    std::optional<std::array<double, 3>> orbit;  // azimuth, elevation (degrees), distance (fit distances)
    double fov = qs::kDefaultFovY;
    std::string mode = "surface";
    std::vector<uint32_t> hide;
    std::map<uint32_t, float> opacity;
    std::map<uint32_t, std::array<float, 3>> colors;
    std::map<uint32_t, bool> visible;
    std::optional<std::array<uint32_t, 6>> clip;  // x0, y0, z0, x1, y1, z1 (upper bounds exclusive)
    std::array<float, 4> background{0, 0, 0, 0};
    unsigned threads = 0;
};

// The settings of a frame: the file's transfer function with the overrides applied in the
// order of `qs render` (colours and visibility, then hidden values, then opacities).
qs::RenderSettings renderSettings(const Core& c, const RenderArgs& a) {
    qs::RenderSettings s;
    s.width = a.width, s.height = a.height;
    s.mode = unwrap(qs::parseRenderMode(a.mode));
    s.threads = a.threads;
    s.background = a.background;
    s.tf = qs::TransferFunction::fromAttributes(c.q.attributes(), c.q.nodata());
    for (const auto& [v, rgb] : a.colors) {
        qs::TfEntry e = s.tf.lookup(v);
        e.rgb = rgb;
        s.tf.set(v, e);
    }
    for (const auto& [v, on] : a.visible) {
        qs::TfEntry e = s.tf.lookup(v);
        e.visible = on;
        s.tf.set(v, e);
    }
    for (uint32_t v : a.hide) s.tf.hide(v);
    for (const auto& [v, o] : a.opacity) check(s.tf.setOpacity(v, o));
    if (a.clip) {
        const auto& b = *a.clip;
        s.clip = qs::Box{b[0], b[1], b[2], b[3], b[4], b[5]};
    }
    const qs::Dims& d = c.q.dims();
    if (a.view && a.orbit) fail(qs::ErrorCode::kInvalidArgument, "give view or camera, not both");
    if (a.orbit) {
        const auto& o = *a.orbit;
        if (!(o[1] > -90 && o[1] < 90) || !(o[2] > 0))
            fail(qs::ErrorCode::kInvalidArgument,
                 "camera: the elevation must be in (-90, 90) degrees and the distance positive");
        s.camera = qs::orbitCamera(d, o[0], o[1], o[2], a.fov);
    } else {
        const qs::OrbitParams p = unwrap(qs::standardViewParams(a.view.value_or(0)));
        s.camera = qs::orbitCamera(d, p.azimuth, p.elevation, p.distance, a.fov);
    }
    check(qs::checkRenderSettings(s, d));
    return s;
}

// Renders a frame: ((h, w, 4) float32 premultiplied RGBA, (h, w) float32 depth).
std::tuple<F32Array, F32Array> render(Core& c, const RenderArgs& a) {
    const qs::RenderSettings s = renderSettings(c, a);
    std::shared_ptr<const RenderCache> cache = c.render;
    if (!cache || cache->snapshot.sections().nodes.data() != c.q.sections().nodes.data() ||
        cache->snapshot.sections().mipmaps.data() != c.q.sections().mipmaps.data()) {
        auto fresh = std::make_shared<RenderCache>();
        fresh->snapshot = c.q;  // shares the sections
        {
            nb::gil_scoped_release release;
            fresh->renderer.emplace(unwrap(qs::QuadStackRenderer::create(fresh->snapshot, a.threads)));
        }
        c.render = cache = std::move(fresh);
    }
    qs::Image img;
    {
        nb::gil_scoped_release release;
        check(cache->renderer->renderInto(s, img));
    }
    const size_t w = img.width, h = img.height;
    return {vectorToNumpy(std::move(img.rgba), {h, w, 4}), vectorToNumpy(std::move(img.depth), {h, w})};
}

// --- attributes and georeference ------------------------------------------------------

nb::dict propertiesDict(const qs::AttributeInfo& a) {
    nb::dict d;
    for (const auto& [k, v] : a.properties) d[nb::cast(k)] = v;
    return d;
}

void setProperties(qs::AttributeInfo& a, const nb::dict& d) {
    a.properties.clear();
    for (auto [k, v] : d) a.properties.emplace_back(nb::cast<std::string>(nb::str(k)), nb::cast<std::string>(nb::str(v)));
}

std::array<double, 16> matrixFrom(const Matrix& m) {
    std::array<double, 16> r;
    std::memcpy(r.data(), m.data(), sizeof r);
    if (r[12] != 0 || r[13] != 0 || r[14] != 0 || r[15] != 1)
        fail(qs::ErrorCode::kInvalidArgument, "voxel_to_crs must be affine: its last row must be (0, 0, 0, 1)");
    return r;
}

F64Array matrixArray(const qs::Georeference& g) {
    std::vector<double> m(g.voxelToCrs.begin(), g.voxelToCrs.end());
    return vectorToNumpy(std::move(m), {4, 4});
}

// Applies fn (a point -> point map) to (N, 3) points, into a new (N, 3) array.
template <typename Fn>
F64Array mapPoints(const Points& pts, Fn&& fn) {
    const uint64_t n = pts.shape(0);
    std::vector<double> out(3 * n);
    const double* p = pts.data();
    {
        nb::gil_scoped_release release;
        for (uint64_t i = 0; i < n; ++i) {
            const qs::Vec3 v = fn(qs::Vec3{p[3 * i], p[3 * i + 1], p[3 * i + 2]});
            std::copy(v.begin(), v.end(), out.begin() + 3 * i);
        }
    }
    return vectorToNumpy(std::move(out), {n, 3});
}

// a == other for objects of the same bound type, false for anything else.
template <typename T>
bool equals(const T& a, nb::handle other) {
    return nb::isinstance<T>(other) && a == nb::cast<const T&>(other);
}

std::string georefRepr(const qs::Georeference& g) {
    std::string s = "Georeference(";
    s += g.epsg ? "epsg=" + std::to_string(g.epsg) : std::string("epsg=None");
    if (!g.wkt.empty()) s += ", wkt=<" + std::to_string(g.wkt.size()) + " chars>";
    const auto& m = g.voxelToCrs;
    char buf[160];
    std::snprintf(buf, sizeof buf, ", origin=(%.12g, %.12g, %.12g)", m[3], m[7], m[11]);
    s += buf;
    s += std::string(", vertical='") + verticalName(g.vertical) + "'";
    if (!g.verticalDatum.empty()) s += ", vertical_datum='" + g.verticalDatum + "'";
    return s + ")";
}

}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "Compiled core of the quadstack package (nanobind over libqs). Use the `quadstack` package instead.";
    nb::register_exception_translator(translateStatusError);
    m.attr("VERSION") = qs::kVersionString;
    m.attr("FORMAT_VERSION") = std::to_string(qs::kFormatMajor) + "." + std::to_string(qs::kFormatMinor);
    m.def("error_code_name", [](int code) { return std::string(qs::errorCodeName(qs::ErrorCode(code))); }, "code"_a,
          "Short stable name of a libqs error code, e.g. 'checksum-mismatch' for 6.");

    nb::class_<qs::AttributeInfo>(m, "Attribute",
                                  "What one voxel value means: a display name (e.g. a stratigraphic unit), an sRGB "
                                  "colour with opacity (0..255 each) and free key/value properties.")
        .def(
            "__init__",
            [](qs::AttributeInfo* a, uint32_t value, std::string name, std::optional<std::array<uint8_t, 4>> rgba,
               std::optional<nb::dict> properties) {
                new (a) qs::AttributeInfo();
                a->value = value;
                a->name = std::move(name);
                a->rgba = rgba ? *rgba : qs::defaultAttributeColour(value);
                if (properties) setProperties(*a, *properties);
            },
            "value"_a, "name"_a = "", "rgba"_a = nb::none(), "properties"_a = nb::none(),
            "An entry for voxel value `value`; rgba defaults to the library's distinct colour for the value.")
        .def_rw("value", &qs::AttributeInfo::value, "The voxel value this entry describes.")
        .def_rw("name", &qs::AttributeInfo::name, "UTF-8 display name.")
        .def_rw("rgba", &qs::AttributeInfo::rgba, "sRGB colour and opacity, 0..255 each.")
        .def_prop_rw("properties", &propertiesDict, &setProperties, "Free key/value properties (str -> str).")
        .def("__eq__", &equals<qs::AttributeInfo>, "other"_a)
        .def("__repr__", [](const qs::AttributeInfo& a) {
            return "Attribute(value=" + std::to_string(a.value) + ", name='" + a.name + "', rgba=(" +
                   std::to_string(a.rgba[0]) + ", " + std::to_string(a.rgba[1]) + ", " + std::to_string(a.rgba[2]) +
                   ", " + std::to_string(a.rgba[3]) + "))";
        });

    nb::class_<qs::Georeference>(
        m, "Georeference",
        "How voxel indices map to a coordinate reference system: the corner of voxel (i, j, k) is at "
        "voxel_to_crs @ (i, j, k, 1) in the CRS (EPSG code and/or WKT, kept verbatim).")
        .def(
            "__init__",
            [](qs::Georeference* g, std::optional<Matrix> m, uint32_t epsg, std::string wkt, const std::string& vertical,
               std::string datum, std::string unit) {
                new (g) qs::Georeference();
                if (m) g->voxelToCrs = matrixFrom(*m);
                g->epsg = epsg;
                g->wkt = std::move(wkt);
                g->vertical = parseVertical(vertical);
                g->verticalDatum = std::move(datum);
                g->linearUnit = std::move(unit);
            },
            "voxel_to_crs"_a = nb::none(), "epsg"_a = 0, "wkt"_a = "", "vertical"_a = "up", "vertical_datum"_a = "",
            "linear_unit"_a = "metre",
            "A georeference from a 4x4 row-major affine matrix (identity when None), an EPSG code (0: none), a WKT "
            "string, the vertical axis ('up': CRS Z is elevation, 'down': depth), the vertical datum and unit.")
        .def_static(
            "from_origin_spacing",
            [](std::array<double, 3> origin, std::array<double, 3> spacing, double rotation, const std::string& vertical,
               uint32_t epsg, std::string wkt, std::string datum) {
                for (double s : spacing)
                    if (!(s > 0)) fail(qs::ErrorCode::kInvalidArgument, "spacing must be positive along every axis");
                qs::Georeference g = qs::Georeference::fromOriginSpacing(origin, spacing, rotation, parseVertical(vertical));
                g.epsg = epsg;
                g.wkt = std::move(wkt);
                g.verticalDatum = std::move(datum);
                return g;
            },
            "origin"_a, "spacing"_a, "rotation"_a = 0.0, "vertical"_a = "up", "epsg"_a = 0, "wkt"_a = "",
            "vertical_datum"_a = "",
            "A georeference from the CRS position of the corner of voxel (0, 0, 0), the voxel spacing (CRS units per "
            "voxel along i, j, k; positive) and a rotation of the i/j axes about the vertical (degrees, "
            "counter-clockwise from CRS X). With vertical='down', CRS Z is a depth: Z = origin[2] - k * spacing[2].")
        .def_prop_rw("voxel_to_crs", &matrixArray,
                     [](qs::Georeference& g, const Matrix& m) { g.voxelToCrs = matrixFrom(m); },
                     nb::for_getter(nb::rv_policy::automatic),
                     "The 4x4 row-major voxel -> CRS affine matrix (a copy; assign a new one to change it).")
        .def_rw("epsg", &qs::Georeference::epsg, "EPSG code of the (horizontal or compound) CRS; 0: none.")
        .def_rw("wkt", &qs::Georeference::wkt, "WKT of the CRS, verbatim; may be empty.")
        .def_prop_rw(
            "vertical", [](const qs::Georeference& g) { return std::string(verticalName(g.vertical)); },
            [](qs::Georeference& g, const std::string& v) { g.vertical = parseVertical(v); },
            "'up' when CRS Z is an elevation (grows with k), 'down' when it is a depth.")
        .def_rw("vertical_datum", &qs::Georeference::verticalDatum, "Vertical datum, e.g. 'NAP'; may be empty.")
        .def_rw("linear_unit", &qs::Georeference::linearUnit, "Linear unit of the CRS, e.g. 'metre'.")
        .def(
            "voxel_to_world",
            [](const qs::Georeference& g, const Points& p) {
                return mapPoints(p, [&g](const qs::Vec3& v) { return qs::voxelToCrs(g, v); });
            },
            "points"_a, "(N, 3) continuous voxel points (x, y, z) to CRS points (X, Y, Z).")
        .def(
            "world_to_voxel",
            [](const qs::Georeference& g, const Points& p) {
                const InverseAffine inv(g);
                return mapPoints(p, inv);
            },
            "points"_a, "(N, 3) CRS points (X, Y, Z) to continuous voxel points (x, y, z).")
        .def(
            "geotransform",
            [](const qs::Georeference& g) {
                const auto gt = unwrap(qs::columnGeotransform(g));
                return std::make_tuple(gt[0], gt[1], gt[2], gt[3], gt[4], gt[5]);
            },
            "GDAL geotransform of the column grid: the corner (i, j) is at X = gt[0] + i*gt[1] + j*gt[2], "
            "Y = gt[3] + i*gt[4] + j*gt[5] (row j = voxel y). UnsupportedError when X/Y depend on k.")
        .def("__eq__", &equals<qs::Georeference>, "other"_a)
        .def("__repr__", &georefRepr)
        .def("__getstate__",
             [](const qs::Georeference& g) {
                 return std::make_tuple(g.voxelToCrs, g.epsg, g.wkt, std::string(verticalName(g.vertical)), g.verticalDatum,
                                        g.linearUnit);
             })
        .def("__setstate__",
             [](qs::Georeference& g, const std::tuple<std::array<double, 16>, uint32_t, std::string, std::string,
                                                      std::string, std::string>& s) {
                 new (&g) qs::Georeference();
                 g.voxelToCrs = std::get<0>(s);
                 g.epsg = std::get<1>(s);
                 g.wkt = std::get<2>(s);
                 g.vertical = parseVertical(std::get<3>(s));
                 g.verticalDatum = std::get<4>(s);
                 g.linearUnit = std::get<5>(s);
             });

    nb::class_<Core>(m, "Core", "A QuadStack held by the compiled module (wrapped by quadstack.QuadStack).")
        .def_static(
            "build",
            [](const VolumeIn& a, const std::string& codec, uint32_t blockSize, uint32_t maxError, uint32_t minThickness,
               uint32_t attrTolerance, bool merge, bool absorb, std::optional<uint32_t> nodata, bool mipmaps,
               uint32_t mipFirstLevel, unsigned threads) {
                BuildArgs b;
                b.codec = codec, b.blockSize = blockSize, b.maxError = maxError, b.minThickness = minThickness;
                b.attrTolerance = attrTolerance, b.merge = merge, b.absorbPinchOuts = absorb, b.nodata = nodata;
                b.mipmaps = mipmaps, b.mipFirstLevel = mipFirstLevel, b.threads = threads;
                return build(a, b);
            },
            "array"_a, "codec"_a = "auto", "block_size"_a = 0, "max_error"_a = 0, "min_thickness"_a = 0,
            "attr_tolerance"_a = 0, "merge"_a = true, "absorb_pinch_outs"_a = true, "nodata"_a = nb::none(),
            "mipmaps"_a = true, "mip_first_level"_a = qs::MipmapOptions{}.firstLevel, "threads"_a = 0,
            "Builds from a C-contiguous (z, y, x) uint8/uint16/uint32 array, used in place (no copy); the GIL is "
            "released during the build.")
        .def_static("open", &openFile, "path"_a, "verify"_a = true, "check_invariant"_a = false,
                    "Maps a .qs file (queries read the mapping in place).")
        .def_static("from_bytes", &fromBytes, "data"_a, "verify"_a = true, "check_invariant"_a = false,
                    "Reads the bytes of a .qs file (copied).")
        .def(
            "save",
            [](const Core& c, const std::string& path) {
                const qs::QuadStack snapshot = c.q;  // shares the sections; the GIL is released below
                nb::gil_scoped_release release;
                check(qs::writeFile(snapshot, path));
            },
            "path"_a, "Writes a .qs file atomically (temporary file, fsync, rename).")
        .def(
            "to_bytes",
            [](const Core& c) {
                const std::vector<uint8_t> b = unwrap(qs::serialize(c.q));
                return nb::bytes(reinterpret_cast<const char*>(b.data()), b.size());
            },
            "The bytes of the .qs file.")
        .def_prop_ro("dims", [](const Core& c) { return std::array<uint32_t, 3>{c.q.dims().w, c.q.dims().h, c.q.dims().d}; },
                     "(w, h, d) in voxels.")
        .def_prop_ro("dtype", [](const Core& c) { return std::string(dtypeName(c.q.type())); }, "numpy dtype name.")
        .def_prop_ro("nodata", [](const Core& c) { return c.q.nodata(); }, "The nodata value, or None.")
        .def_prop_ro("core_bytes", [](const Core& c) { return c.q.coreBytes(); },
                     "Bytes of the core sections (tree, gstacks, heightfields, palette).")
        .def_prop_ro("mipmap_bytes", [](const Core& c) { return c.q.sections().mipmaps.size(); },
                     "Bytes of the optional min-max mipmaps.")
        .def("stats", &stats, "Build statistics (structure only for a QuadStack read from a file).")
        .def_prop_rw(
            "metadata", [](const Core& c) { return c.q.metadata(); },
            [](Core& c, std::string s) { c.q.setMetadata(std::move(s)); }, "The JSON metadata section (a string).")
        .def_prop_rw(
            "attributes", [](const Core& c) { return c.q.attributes().entries(); },
            [](Core& c, std::vector<qs::AttributeInfo> v) {
                qs::AttributeTable t;
                for (auto& a : v) t.set(std::move(a));
                c.q.setAttributes(std::move(t));
            },
            "The attribute table, sorted by value.")
        .def_prop_rw(
            "georef", [](const Core& c) { return c.q.georef(); },
            [](Core& c, std::optional<qs::Georeference> g) {
                if (g) (void)InverseAffine(*g);  // kInvalidArgument for a singular map
                c.q.setGeoref(std::move(g));
            },
            "The georeference, or None.")
        .def("validate",
             [](const Core& c, bool invariant) {
                 nb::gil_scoped_release release;
                 check(qs::validateStructure(c.q));
                 if (invariant) check(qs::validateInvariant(c.q));
             },
             "invariant"_a = true, "Structural checks, and with invariant=True the layering invariant at every column.")
        .def("sample_voxel", &sampleVoxel, "points"_a, "out"_a, "outside"_a = nb::none(), "threads"_a = 0)
        .def("sample_world", &sampleWorld, "points"_a, "out"_a, "outside"_a = nb::none(), "threads"_a = 0)
        .def("sample_lonlat", &sampleLonLat, "points"_a, "out"_a, "outside"_a = nb::none(), "threads"_a = 0)
        .def("lonlat_to_crs",
             [](const Core& c, const Points& p, PointsOut out) { convertLonLat(c, p, out, true); }, "points"_a, "out"_a)
        .def("crs_to_lonlat",
             [](const Core& c, const Points& p, PointsOut out) { convertLonLat(c, p, out, false); }, "points"_a, "out"_a)
        .def("decode_box_into", &decodeBoxInto, "lo"_a, "hi"_a, "out"_a, "threads"_a = 0,
             "Decodes voxels [lo, hi) ((x, y, z) each) into a C-contiguous (z, y, x) array.")
        .def("column", &column, "x"_a, "y"_a, "Runs of column (x, y) bottom-up: (values, bottoms, tops).")
        .def("borehole", &borehole, "x"_a, "y"_a,
             "The column under CRS point (x, y), top-down: (values, tops, bottoms, thicknesses, (i, j)).")
        .def(
            "render",
            [](Core& c, uint32_t width, uint32_t height, std::optional<uint32_t> view,
               std::optional<std::array<double, 3>> camera, double fov, const std::string& mode,
               std::vector<uint32_t> hide, std::map<uint32_t, float> opacity,
               std::map<uint32_t, std::array<float, 3>> colors, std::map<uint32_t, bool> visible,
               std::optional<std::array<uint32_t, 6>> clip, std::array<float, 4> background, unsigned threads) {
                RenderArgs a;
                a.width = width, a.height = height, a.view = view, a.orbit = camera, a.fov = fov, a.mode = mode;
                a.hide = std::move(hide), a.opacity = std::move(opacity), a.colors = std::move(colors);
                a.visible = std::move(visible), a.clip = clip, a.background = background, a.threads = threads;
                return render(c, a);
            },
            "width"_a, "height"_a, "view"_a = nb::none(), "camera"_a = nb::none(), "fov"_a = qs::kDefaultFovY,
            "mode"_a = "surface", "hide"_a = std::vector<uint32_t>{}, "opacity"_a = std::map<uint32_t, float>{},
            "colors"_a = std::map<uint32_t, std::array<float, 3>>{}, "visible"_a = std::map<uint32_t, bool>{},
            "clip"_a = nb::none(), "background"_a = std::array<float, 4>{0, 0, 0, 0}, "threads"_a = 0,
            "Ray casts a frame on the CPU from the sections (qs/render.h): ((h, w, 4) float32 premultiplied RGBA, "
            "(h, w) float32 depth in voxel units, inf where nothing is shown); the GIL is released.")
        .def("surface", &surface, "value"_a, "which"_a = "top", "occurrence"_a = "envelope", "world"_a = false,
             "(h, w) float64 grid of the top or bottom of a unit; NaN where absent.");
}
