// QuadStack converters — internals shared by the representations (not installed).
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>

#include "qs/convert/representation.h"
#include "qs/detail/parallel.h"
#include "qs/quadstack.h"
#include "qs/volume.h"

namespace qs::convert::detail {

// One factory per implementation file.
std::unique_ptr<Representation> makeDenseRepresentation(const RepresentationOptions& options);
std::unique_ptr<Representation> makeSbrRepresentation(const RepresentationOptions& options);
std::unique_ptr<Representation> makeOctreeRepresentation(const RepresentationOptions& options);
std::unique_ptr<Representation> makeGigaVoxelsRepresentation(const RepresentationOptions& options);
std::unique_ptr<Representation> makeBlock444Representation(const RepresentationOptions& options);
std::unique_ptr<Representation> makeOpenVdbRepresentation(const RepresentationOptions& options);
std::unique_ptr<Representation> makeNetcdf4Representation(const RepresentationOptions& options);
std::unique_ptr<Representation> makeZstdRepresentation(const RepresentationOptions& options);
std::unique_ptr<Representation> makeXzRepresentation(const RepresentationOptions& options);
std::unique_ptr<Representation> makeQuadStackRepresentation(const RepresentationOptions& options);

// Little-endian loads and stores at any alignment (the project supports little-endian
// hosts only, see qs/detail/bytes.h).
template <typename T>
inline T loadLe(const uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}
template <typename T>
inline void storeLe(uint8_t* p, T v) {
    std::memcpy(p, &v, sizeof(T));
}

// Calls fn(T{}) with T the C++ type of an attribute type (uint8_t, uint16_t, uint32_t).
template <typename Fn>
inline decltype(auto) withValueType(AttrType t, Fn&& fn) {
    switch (t) {
        case AttrType::kU8: return fn(uint8_t{});
        case AttrType::kU16: return fn(uint16_t{});
        default: return fn(uint32_t{});
    }
}

// Value i of a dense array of `bytes`-wide values.
inline uint32_t loadValue(const uint8_t* p, uint64_t i, size_t bytes) {
    switch (bytes) {
        case 1: return p[i];
        case 2: return loadLe<uint16_t>(p + 2 * i);
        default: return loadLe<uint32_t>(p + 4 * i);
    }
}

// Copies the voxels of `box` with z in [zLo, zHi) out of consecutive xy planes of a
// w × h grid (x fastest; `planes` starts at plane zFirst) into `out`, laid out as the
// whole box (x fastest within the box).
void copyBoxPlanes(const uint8_t* planes, uint32_t w, uint32_t h, uint32_t zFirst, size_t valueBytes,
                   const Box& box, uint32_t zLo, uint32_t zHi, uint8_t* out);

// Splits the z range of `box` into up to 64 chunks and calls fn(zLo, zHi) for each, in
// parallel over `threads` workers (0: all cores).
template <typename Fn>
inline void parallelOverZ(const Box& box, unsigned threads, Fn&& fn) {
    const uint32_t nz = box.z1 - box.z0;
    const uint32_t chunks = nz < 64 ? nz : 64;
    qs::detail::parallelFor(chunks, threads, [&](uint64_t c) {
        fn(box.z0 + uint32_t(uint64_t(nz) * c / chunks), box.z0 + uint32_t(uint64_t(nz) * (c + 1) / chunks));
    });
}

// Number of bits needed for values in [0, v]: 0 for v = 0.
inline uint32_t bitWidth(uint64_t v) { return v ? 64u - uint32_t(__builtin_clzll(v)) : 0u; }

}  // namespace qs::convert::detail
