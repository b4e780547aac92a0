// QuadStack — layer surfaces: where a unit (an attribute value) is, column by column,
// read straight from the tree and the heightfields (docs/ARCHITECTURE.md §5).
//
// A unit's top (or bottom) over the w × h plane is a 2D grid. It is computed by one walk
// of the quadtree that, per node, evaluates the node's interval tops over the node's
// rectangle: a terminal interval of the unit contributes its extent there, a wildcard
// hands its extent down to the child that resolves it. No dense decode and no work per
// voxel: the cost is O(Σ over nodes of area × (intervals + parent wildcards)), the same
// as validateInvariant, and independent of d.
//
// Frames: heights are voxel heights (voxel units, z up): a unit occupying voxels
// z in [b, t) has bottom b and top t, integers in [0, d]. In world coordinates a surface
// is the CRS Z of those heights at the column centres (i + 1/2, j + 1/2) through the
// georeference (qs/georef.h): with a depth axis (VerticalAxis::kDown) the top of a unit
// is then its smaller depth.
//
// Repeated materials: a unit may occur in several separate runs of a column (adjacent
// intervals of the same value are one run, as in QuadStack::column). Occurrence says
// which runs a surface describes; the number of runs per column is reported too.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "qs/georef.h"
#include "qs/quadstack.h"
#include "qs/status.h"

namespace qs {

enum class SurfaceSide : uint8_t {
    kTop = 0,     // upper boundary of the unit (exclusive voxel height of its top)
    kBottom = 1,  // lower boundary (height of its lowest voxel)
};

enum class Occurrence : uint8_t {
    kEnvelope = 0,   // top of the uppermost run, bottom of the lowermost run (default)
    kUppermost = 1,  // top and bottom of the uppermost run
    kLowermost = 2,  // top and bottom of the lowermost run
};

// The extent of one unit in every column. Row-major over the columns, x fastest
// (index y * width + x).
struct UnitExtent {
    uint32_t width = 0, height = 0;  // = dims().w, dims().h
    std::vector<uint32_t> bottom;    // voxel height of the selected bottom; 0 where absent
    std::vector<uint32_t> top;       // voxel height of the selected top; 0 where absent
    std::vector<uint32_t> runs;      // separate runs of the unit in the column; 0: absent

    uint64_t index(uint32_t x, uint32_t y) const { return uint64_t(y) * width + x; }
    bool present(uint32_t x, uint32_t y) const { return runs[index(x, y)] != 0; }
    uint64_t presentColumns() const;
};

// The extent of the unit of attribute `value` in every column of `q`, by one walk of the
// tree (see the header comment). A value that does not occur gives an extent with no
// present column. Fails only on a file whose structure is damaged (kCorrupt); `q` is
// expected to have passed validateStructure (readFile does that).
Expected<UnitExtent> unitExtent(const QuadStack& q, uint32_t value, Occurrence occurrence = Occurrence::kEnvelope);

// A grid of surface heights over the columns, row-major, x fastest; NaN where the unit
// is absent.
struct SurfaceGrid {
    uint32_t width = 0, height = 0;
    std::vector<double> z;

    double at(uint32_t x, uint32_t y) const { return z[uint64_t(y) * width + x]; }
    bool present(uint32_t x, uint32_t y) const { return !std::isnan(at(x, y)); }
};

// The top or bottom of unit `value` in voxel units (see the header comment).
Expected<SurfaceGrid> layerSurface(const QuadStack& q, uint32_t value, SurfaceSide side,
                                   Occurrence occurrence = Occurrence::kEnvelope);

// One side of an extent as a grid: voxel heights, or with `georef` the CRS Z at the
// column centres (kUnsupported when the georeference's horizontal position depends on
// the voxel height, i.e. the CRS X/Y of a column are not the same at every k).
Expected<SurfaceGrid> surfaceGrid(const UnitExtent& extent, SurfaceSide side, const Georeference* georef = nullptr);

// The same as layerSurface in world coordinates: CRS Z (CRS vertical units) at the column
// centres. kInvalidArgument when `q` has no georeference.
Expected<SurfaceGrid> layerSurfaceWorld(const QuadStack& q, uint32_t value, SurfaceSide side,
                                        Occurrence occurrence = Occurrence::kEnvelope);

// Horizontal placement of the column grid in GDAL's geotransform convention, before any
// row flip: the corner (i, j) of the columns (voxel index space, continuous) is at
//   X = gt[0] + i · gt[1] + j · gt[2],   Y = gt[3] + i · gt[4] + j · gt[5]   (CRS units).
// kUnsupported when the horizontal position depends on the voxel height.
Expected<std::array<double, 6>> columnGeotransform(const Georeference& g);

}  // namespace qs
