// Internal to the compiled module quadstack._core (python/src/quadstack/*.cpp): what
// its binding files share. Errors, arrays and the Core object; each file binds one topic:
//
//   _core.cpp       the module: version, error translation, the binders below in order
//   metadata.cpp    Attribute and Georeference
//   quadstack.cpp   Core: build, open, save, properties, statistics, validation
//   queries.cpp     sampling, coordinate conversion, decoding, columns, boreholes, surfaces
//   render.cpp      the CPU ray caster
//
// (Methods are bound in the order of the committed stub, _core.pyi.)
#pragma once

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

namespace qspy {

// --- errors -------------------------------------------------------------------------

// A libqs error on its way to Python; the translator below raises the exception class
// of its code.
struct StatusError : std::exception {
    qs::Status status;
    explicit StatusError(qs::Status s) : status(std::move(s)) {}
    const char* what() const noexcept override { return status.message().c_str(); }
};

[[noreturn]] inline void fail(qs::ErrorCode code, std::string message) { throw StatusError(qs::Status(code, std::move(message))); }

inline void check(const qs::Status& s) {
    if (!s.isOk()) throw StatusError(s);
}

template <typename T>
inline T unwrap(qs::Expected<T> e) {
    if (!e.hasValue()) throw StatusError(e.status());
    return std::move(e).value();
}

// One name of an enum value a Python argument takes (note: what it means, or null).
template <typename E>
struct Named {
    const char* name;
    E value;
    const char* note = nullptr;
};

// The value that `s` names; else fails with kInvalidArgument, "<what> must be 'a' or 'b'
// (got 's')".
template <typename E, size_t N>
E parseNamed(const std::string& s, const Named<E> (&names)[N], const char* what) {
    std::string choices;
    for (size_t i = 0; i < N; ++i) {
        if (s == names[i].name) return names[i].value;
        choices += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + "'" + names[i].name + "'" +
                   (names[i].note ? std::string(" (") + names[i].note + ")" : "");
    }
    fail(qs::ErrorCode::kInvalidArgument, std::string(what) + " must be " + choices + " (got '" + s + "')");
}
// --- arrays ---------------------------------------------------------------------------

using Points = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using IndexPoints = nb::ndarray<const int64_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using PointsOut = nb::ndarray<double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using VolumeIn = nb::ndarray<nb::ro, nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using VolumeOut = nb::ndarray<nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using ValuesOut = nb::ndarray<nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Matrix = nb::ndarray<const double, nb::shape<4, 4>, nb::c_contig, nb::device::cpu>;

// An output array argument, taken as it is and checked when the function runs, so that
// a read-only, non-contiguous or misshapen array gets an InvalidArgumentError naming the
// argument instead of nanobind's TypeError listing the signature. It is never converted:
// a converted copy would take the results and the caller's array would stay as it was.
// (Its type_caster, below, gives the stub the array's own annotation.)
template <typename Array>
struct Output {
    nb::object obj;
    // `expected` says what the argument must be, e.g. "a C-contiguous 3D array".
    Array get(const char* name, const char* expected) const {
        Array a;
        if (nb::try_cast(obj, a, false)) return a;
        const nb::object flags = nb::getattr(obj, "flags", nb::none());
        if (!flags.is_none() && nb::hasattr(flags, "writeable") && !nb::cast<bool>(flags.attr("writeable")))
            fail(qs::ErrorCode::kInvalidArgument,
                 std::string(name) + " must be a writable array (got a read-only one: flags.writeable is False)");
        std::string got = nb::cast<std::string>(obj.type().attr("__name__"));
        if (nb::hasattr(obj, "shape")) got += " of shape " + nb::cast<std::string>(nb::repr(obj.attr("shape")));
        if (nb::hasattr(obj, "flags") && nb::hasattr(flags, "c_contiguous") && !nb::cast<bool>(flags.attr("c_contiguous")))
            got += ", not C-contiguous";
        fail(qs::ErrorCode::kInvalidArgument, std::string(name) + " must be " + expected + " (got " + got + ")");
    }
};

inline const char* dtypeName(qs::AttrType t) {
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

inline std::string pointText(const double* p) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "(%.17g, %.17g, %.17g)", p[0], p[1], p[2]);
    return buf;
}

inline std::string dimsText(const qs::Dims& d) {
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
inline bool voxelOf(const qs::Vec3& v, const qs::Dims& d, uint32_t (&ijk)[3]) {
    const double fx = std::floor(v[0]), fy = std::floor(v[1]), fz = std::floor(v[2]);
    if (!(fx >= 0 && fy >= 0 && fz >= 0 && fx < d.w && fy < d.h && fz < d.d)) return false;
    ijk[0] = uint32_t(fx), ijk[1] = uint32_t(fy), ijk[2] = uint32_t(fz);
    return true;
}

using U32Array = nb::ndarray<nb::numpy, uint32_t>;
using F64Array = nb::ndarray<nb::numpy, double>;
using F32Array = nb::ndarray<nb::numpy, float>;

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

// --- the binders, in the order _core.cpp calls them ------------------------------------

void bindMetadata(nb::module_& m);                  // metadata.cpp
nb::class_<Core> bindQuadStack(nb::module_& m);     // quadstack.cpp
void bindQueries(nb::class_<Core>& core);           // queries.cpp
void bindRender(nb::class_<Core>& core);            // render.cpp
void bindSurface(nb::class_<Core>& core);           // queries.cpp

}  // namespace qspy

namespace nanobind::detail {
// Any object binds to an Output (checked by Output::get); the stub shows the array type.
template <typename Array>
struct type_caster<qspy::Output<Array>> {
    NB_TYPE_CASTER(qspy::Output<Array>, make_caster<Array>::Name)
    bool from_python(handle src, uint32_t, cleanup_list*) noexcept {
        value.obj = borrow(src);
        return true;
    }
};
}  // namespace nanobind::detail
