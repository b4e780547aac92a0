// QuadStack — lossy transforms of an SBR, applied before the build (docs/ARCHITECTURE.md §3).
//
// Three transforms, in this order, each producing a well-formed SBR (so the build, and
// with it the ordering of the interval tops, works exactly as for lossless input):
//   1. attribute tolerance A: distinct values whose span is at most A are merged into the
//      most frequent one of them (for quantised scalar fields such as densities);
//   2. minimum thickness T: runs thinner than T voxels fold into their neighbours (the
//      thinnest first; split at its middle between two neighbours, wholly into the only
//      neighbour at the bottom or top of a column);
//   3. maximum height error E: every run top t < d moves to Q(t), a monotone quantiser on
//      the grid {k · (2E + 1)} ∪ {d}:  Q(t) = min((2E + 1) · floor((t + E) / (2E + 1)), d),
//      Q(d) = d. |Q(t) − t| <= E, and t1 <= t2 implies Q(t1) <= Q(t2), so the tops of a
//      column stay ordered and the column still ends at d. A run whose two tops meet
//      keeps zero thickness instead of disappearing: every column keeps its attribute
//      sequence, so the tree of the build is the lossless one and only the heights get
//      cheaper (the block codec stores grid indices: log2(2E + 1) bits fewer per
//      residual). Dropping such runs would scatter pinch-outs over the plane and grow the
//      tree far more than the heights shrink.
// E = T = A = 0 leaves the SBR unchanged (bit-exact).
#pragma once

#include <cstdint>
#include <limits>

#include "qs/sbr.h"
#include "qs/status.h"

namespace qs {

struct LossyOptions {
    uint32_t maxError = 0;       // E (voxels): largest displacement of a run top
    uint32_t minThickness = 0;   // T (voxels): runs thinner than this fold away (0, 1: off)
    uint32_t attrTolerance = 0;  // A (attribute units): largest span of merged values
    bool active() const { return maxError > 0 || minThickness > 1 || attrTolerance > 0; }
};

// What a lossy transform did to the volume, measured against the input.
struct LossyReport {
    bool lossy = false;
    uint64_t voxels = 0;
    uint64_t changedVoxels = 0;   // voxels whose value differs from the input
    double changedFraction = 0;   // changedVoxels / voxels
    // Voxel error (voxels): per voxel, the distance along z to the nearest voxel of its
    // input column that holds its new value (0 where unchanged). Over the voxels whose
    // new value occurs in their input column; the others are counted as unmatched
    // (only attribute merges produce them).
    uint32_t maxVoxelError = 0;
    double meanVoxelError = 0;
    uint64_t unmatchedVoxels = 0;
    // Height error (voxels): displacement of the run tops by the quantiser (step 3), over
    // the tops below d it saw.
    uint32_t maxHeightError = 0;
    double meanHeightError = 0;
    uint64_t quantisedTops = 0;
    // Value error (attribute units) over all voxels; PSNR against the input's value
    // range (max − min, or the type's maximum when the input is constant); +inf when
    // nothing changed.
    uint32_t maxValueError = 0;
    double rmse = 0;
    double psnr = std::numeric_limits<double>::infinity();
    // Structure
    uint64_t runsBefore = 0, runsAfter = 0;  // runs of non-zero thickness
    uint64_t valuesBefore = 0, valuesAfter = 0;  // distinct attribute values
    uint64_t foldedRuns = 0;                     // runs removed by the minimum thickness
};

// The quantiser of step 3: Q(t) for a column of depth d (see above).
inline uint32_t quantizeTop(uint32_t t, uint32_t maxError, uint32_t d) {
    if (t >= d || maxError == 0) return t;
    const uint64_t s = 2 * uint64_t(maxError) + 1;
    const uint64_t q = (uint64_t(t) + maxError) / s * s;
    return uint32_t(q < d ? q : d);
}

// Applies the transforms of `options` to `input` (threads = 0: all cores) and, when
// report is given, measures the result against the input (compareSbr). With no option
// active, returns a copy of the input. The result may hold runs of zero thickness
// (Sbr::fromArrays with allowEmptyRuns).
Expected<Sbr> applyLossy(const Sbr& input, const LossyOptions& options, LossyReport* report = nullptr,
                         unsigned threads = 0);

// Measures `lossy` against `reference` (same dims and type): the voxel, value and
// structure fields of LossyReport (the height-error fields stay 0). O(runs).
Expected<LossyReport> compareSbr(const Sbr& reference, const Sbr& lossy, unsigned threads = 0);

}  // namespace qs
