// QuadStack converters — a unit's surface, or its solid, as a triangle mesh (CGAL).
//
// Mesh of the top: one vertex per present column at the column centre (i + 1/2, j + 1/2)
// and the unit's top height there (the surface samples of qs::unitExtent), two triangles
// per cell between four present columns (the diagonal with the smaller height step).
// Cells with an absent corner are holes, so the mesh covers the unit's footprint down to
// the column centres of its border; a present column with no full cell around it is not
// in the mesh (MeshStats::uncoveredColumns). Where two parts of the footprint touch only
// at one column centre (two diagonal cells), that vertex is split in two so the mesh is
// a 2-manifold; the parts then touch at that point (for a solid, along that vertical
// edge).
//
// Solid (--solid): the same triangulation at the top heights (normals up) and at the
// bottom heights (normals down), closed by vertical walls along every border edge: a
// closed, outward-oriented 2-manifold. Top and bottom share one 2D triangulation and
// the unit is at least one voxel thick at every vertex, so they never cross.
//
// Simplification (maxError > 0): CGAL's edge collapse (Surface_mesh_simplification)
// with a custom placement and cost. Every collapse is a half-edge collapse (the kept
// vertex stays at its own position, so every output vertex lies exactly on the true
// surface) and is accepted only if, for every column centre under the changed triangles,
// the new mesh's height there differs from the column's true height by at most maxError
// (for a solid, on the top and the bottom). The bound is checked against the original
// samples, never against an intermediate mesh, so errors do not accumulate:
//   E bounds, at every column centre covered by the mesh, the distance along the
//   vertical voxel axis between the mesh and the true surface, in CRS vertical units
//   (|spacing_z| × voxels; voxels without a georeference).
// The 2D footprint is kept exactly: border vertices are only removed where they lie on a
// straight border segment (never for a solid), and a collapse must leave every changed
// triangle with a positive area in the plan view. stats.maxError is the error measured
// after simplification over all covered column centres.
//
// Output: world coordinates through the georeference (voxel coordinates without one),
// faces oriented so that normals keep pointing up / outward after the map, written
// atomically in one of:
//   .ply  binary PLY (CGAL::IO::write_polygon_mesh)
//   .obj  Wavefront OBJ, .off  Object File Format (CGAL; 17 significant digits)
//   .stl  ASCII STL (CGAL::IO::write_STL; 17 significant digits: binary STL holds 32-bit
//         floats, which round projected coordinates of a few 100 km to centimetres)
//   .ts   GOCAD TSurf 1 (the ASCII surface format of GOCAD/SKUA, read by GemPy, Petrel,
//         LoopStructural and ParaView readers): a HEADER with the surface's name and
//         colour, GOCAD_ORIGINAL_COORDINATE_SYSTEM with the CRS name, the axis unit of the
//         georeference and ZPOSITIVE Elevation or Depth (the georeference's vertical axis),
//         then TFACE with VRTX (numbered from 1) and TRGL records, and END.
//   .vtp  VTK XML PolyData (qs/convert/vtk.h: zlib-compressed Float64 points, point data
//         `elevation` or `depth`, field data `unit_value`, `unit_name`, `unit_color`, `epsg`,
//         `crs_wkt`)
// No mesh format but .vtp has a CRS field: with a CRS, a .prj lies beside every format.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "qs/georef.h"
#include "qs/status.h"
#include "qs/surface.h"

namespace qs::convert {

struct MeshOptions {
    double maxError = 0.0;  // CRS vertical units (voxels without a georeference); 0: no simplification
    bool solid = false;     // closed solid between the bottom and the top
    std::optional<uint32_t> value;  // the unit's value, in formats that carry one (.vtp)
    std::string name;       // the surface's name in formats that carry one (.ts, .vtp); "" gives "surface"
    std::array<uint8_t, 4> rgba{160, 160, 160, 255};  // its colour (.ts *solid*color, .vtp unit_color)
};

// The mesh extensions writeUnitMesh accepts, lower case with the dot.
inline constexpr const char* kMeshExtensions[] = {".ply", ".obj", ".off", ".stl", ".ts", ".vtp"};

struct MeshStats {
    uint64_t verticesBefore = 0, facesBefore = 0;  // the mesh (or solid) at full resolution
    uint64_t verticesAfter = 0, facesAfter = 0;    // written mesh
    uint64_t splitVertices = 0;     // column centres split in two to keep the mesh manifold
    uint64_t uncoveredColumns = 0;  // present columns with no full cell around them
    double maxError = 0.0;          // measured, same units as MeshOptions::maxError
    double seconds = 0.0;           // build + simplification (not the write)
    std::string prjPath;            // the .prj written beside the mesh (the CRS as ESRI WKT); "" when none
};

// Builds the mesh of `extent` (its top, or its solid), simplifies it and writes it to
// `path` (.ply, .obj, .off, .stl, .ts or .vtp), and with a georeference that declares a CRS, its .prj
// beside it (writePrj in qs/convert/grid.h). kInvalidArgument when the unit has no full cell (nothing to
// mesh) or for an unknown extension; kIoError when writing fails.
Expected<MeshStats> writeUnitMesh(const std::string& path, const UnitExtent& extent, const Georeference* georef,
                                  const MeshOptions& options = {});

}  // namespace qs::convert
