// QuadStack datasets — seeded synthetic layered volumes.
//
// Look-alikes of the five datasets of the paper's Table 1 (Graciano et al., TVCG 2020,
// §7.2: two geological models, a battery electrode, a wing, a magnetic reconnection
// snapshot), the project's default 10-layer geological volume, and worst and edge
// cases. Every family is a pure function of (family, seed, dims, type): the same
// parameters give byte-identical volumes on any machine and with any thread count,
// because the generators use integer hashing and IEEE double arithmetic (+ - * / and
// sqrt, all correctly rounded) only, never libm's transcendental functions.
//
// A generated volume is delivered as a SlabSource (z-slabs, bottom-up), so that volumes
// far larger than memory stream to a file or into the SBR builder. Memory held by a
// source is a per-column cache (a few bytes per run of the layered families), never a
// copy of the volume.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "qs/attributes.h"
#include "qs/quadstack.h"
#include "qs/sbr.h"
#include "qs/source.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs::gen {

// Version of the generators' output. It changes whenever any family's bytes change for
// the same parameters (datasets-gen/sha256.txt is tied to it).
inline constexpr const char* kGeneratorVersion = "qsgen-1";

// What a family models and how it is laid out at scale 1.
struct FamilyInfo {
    std::string name;         // e.g. "terrain1"
    std::string description;  // one line
    Dims dims;                // dims at scale 1 (the paper's resolution where it has one)
    uint32_t valueCount = 0;  // number of distinct values the family uses (layers/units/levels)
    AttributeTable attributes;  // value -> name and colour (empty for unnamed values)
    std::optional<uint32_t> nodata;  // the value that means "no data" (air), if any
    std::array<double, 3> voxelSize{1.0, 1.0, 1.0};  // size of a voxel at scale 1 (metres)
    // z is scaled by max(scale, minZScale): layered families keep their thin units at
    // least a voxel or two thick at small scales.
    double minZScale = 0.0;
    double previewZ = 0.5;  // height (fraction of d) of the horizontal preview slice
};

// Names of all families, in a stable order.
std::vector<std::string> familyNames();
// Description of a family; kNotFound for an unknown name.
Expected<FamilyInfo> familyInfo(std::string_view name);

struct GenParams {
    std::string family;
    double scale = 1;             // x and y are multiplied by scale (z: see FamilyInfo)
    uint64_t seed = 1;
    std::optional<Dims> dims;     // overrides scale: the family's model sampled on these dims
    AttrType type = AttrType::kU8;  // storage type; the values are the same for every type
    unsigned threads = 0;         // worker threads, 0: all cores (never changes the bytes)
};

// The dims a GenParams resolves to: dims when given, else the family's dims scaled
// (each axis rounded to nearest, at least 1). Fails for an unknown family, a scale that
// is not a positive finite number, or dims that are zero or overflow (checkDims).
Expected<Dims> resolveDims(const GenParams& params);

// A source that generates the volume slab by slab. Reads may come in any order and
// with any slab size; the bytes do not depend on them. The first read builds the
// per-column cache (parallel over rows).
Expected<std::unique_ptr<SlabSource>> makeSource(const GenParams& params);

// The whole volume in memory.
Expected<Volume> generate(const GenParams& params);

// The voxels of a box of the volume (x fastest within the box), e.g. a slice. Only the
// rows the box covers are computed.
Expected<Volume> generateBox(const GenParams& params, const Box& box);

// Layering statistics of a volume, from its SBR.
struct VolumeStats {
    Dims dims;
    AttrType type = AttrType::kU8;
    uint64_t distinctValues = 0;      // values present anywhere
    uint64_t layers = 0;              // values present other than nodata (units, levels)
    double meanRunsPerColumn = 0;     // runs (maximal same-value z-intervals) per column
    uint32_t minRunsPerColumn = 0;
    uint32_t maxRunsPerColumn = 0;    // the paper's "max layers" (Table 1)
    uint64_t distinctSequences = 0;   // distinct column value sequences (bottom-up)
    uint64_t sbrRuns = 0;
    uint64_t sbrCompactBytes = 0;     // Sbr::compactBytes()

    double sbrBitsPerVoxel() const {
        const uint64_t n = dims.voxels();
        return n ? double(sbrCompactBytes) * 8.0 / double(n) : 0.0;
    }
};

// Statistics of an SBR; `nodata` is excluded from `layers`.
VolumeStats computeStats(const Sbr& sbr, std::optional<uint32_t> nodata);
// Generates the family's volume (streaming, never held whole) and measures it.
Expected<VolumeStats> familyStats(const GenParams& params);

// Writes a PNG preview: a vertical slice (xz at y = h/2, z up) and a horizontal slice
// (xy at z = previewZ · d, y up) side by side, coloured by the family's attribute
// colours (qs::defaultAttributeColour for values without one). Written atomically.
Status writePreview(const GenParams& params, const std::string& pngPath);

}  // namespace qs::gen
