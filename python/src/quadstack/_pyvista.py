"""PyVista (VTK) conversions: the volume as ImageData, a unit's surface or solid as PolyData.

Needs pyvista (``pip install quadstack[pyvista]`` or ``pip install pyvista``); nothing here
is imported by ``import quadstack``. What comes out can be saved in VTK's own formats
(``.vti``, ``.vtp``, ``.vtk``, ``.stl``...) with ``.save()`` and shown in ParaView.

Geometry follows the georeference: the corner of voxel (i, j, k) is at
``voxel_to_crs @ (i, j, k, 1)``, so the ImageData's origin is the CRS position of the corner
of voxel (0, 0, 0), its spacing the lengths of the matrix's columns and its direction
matrix their directions (a rotation of the grid, or a depth axis that points down, is
kept). Without a georeference, voxel units.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ._errors import InvalidArgumentError

if TYPE_CHECKING:  # pragma: no cover
    from ._api import QuadStack

__all__ = ["to_pyvista"]


def _require_pyvista() -> Any:
    try:
        import pyvista
    except ImportError as e:  # pragma: no cover - exercised only without pyvista
        raise ImportError("QuadStack.to_pyvista needs pyvista: pip install pyvista") from e
    return pyvista


def _affine(qs: QuadStack) -> np.ndarray:
    g = qs.georef
    return np.asarray(g.voxel_to_crs, dtype=np.float64) if g is not None else np.eye(4)


def _units_field_data(qs: QuadStack, mesh: Any) -> None:
    attrs = qs.attributes
    if attrs:
        mesh.field_data["unit_values"] = np.array([a.value for a in attrs], dtype=np.int64)
        mesh.field_data["unit_names"] = np.array([a.name for a in attrs], dtype=str)
        mesh.field_data["unit_colors"] = np.array([a.rgba for a in attrs], dtype=np.uint8)
    g = qs.georef
    if g is not None:
        mesh.field_data["epsg"] = np.array([g.epsg], dtype=np.int64)
        if g.wkt:
            mesh.field_data["crs_wkt"] = np.array([g.wkt], dtype=str)


def _volume(qs: QuadStack, threads: int, mask_nodata: bool) -> Any:
    pv = _require_pyvista()
    from ._xarray import variable_name

    m = _affine(qs)
    linear = m[:3, :3]
    spacing = np.linalg.norm(linear, axis=0)
    if not np.all(spacing > 0):
        raise InvalidArgumentError("the georeference maps a voxel axis to a zero length: no ImageData")
    d, h, w = qs.shape
    grid = pv.ImageData(
        dimensions=(w + 1, h + 1, d + 1),
        spacing=tuple(spacing),
        origin=tuple(m[:3, 3]),
        direction_matrix=linear / spacing,
    )
    name = variable_name(qs)
    # (d, h, w) C order is x fastest, then y, then z: VTK's cell order.
    values = qs.to_array(threads=threads)
    grid.cell_data[name] = values.ravel()
    grid.set_active_scalars(name, preference="cell")
    nodata = qs.nodata
    if nodata is not None:
        grid.field_data["nodata"] = np.array([nodata], dtype=np.int64)
        if mask_nodata:  # VTK's blanking: a ghost array that marks the cells hidden
            from vtkmodules.vtkCommonDataModel import vtkDataSetAttributes

            hidden = values.ravel() == nodata
            if hidden.any():
                ghost = np.where(hidden, vtkDataSetAttributes.HIDDENCELL, 0).astype(np.uint8)
                grid.cell_data[vtkDataSetAttributes.GhostArrayName()] = ghost
    _units_field_data(qs, grid)
    return grid


def _cells(present: np.ndarray) -> np.ndarray:
    """Flat indices (j * (w - 1) + i) of the cells whose four column centres are present."""
    return np.flatnonzero((present[:-1, :-1] & present[1:, :-1] & present[:-1, 1:] & present[1:, 1:]).ravel())


def _unit_mesh(qs: QuadStack, unit: int | str, kind: str, which: str, occurrence: str) -> Any:
    pv = _require_pyvista()
    top = qs.surface(unit, "bottom" if kind == "surface" and which == "bottom" else "top", occurrence=occurrence).z
    h, w = top.shape
    present = ~np.isnan(top)
    if h < 2 or w < 2 or _cells(present).size == 0:
        raise InvalidArgumentError(
            f"unit {unit!r} has no cell of four neighbouring columns: there is no surface to mesh"
        )
    cells = _cells(present)
    ci, cj = cells % (w - 1), cells // (w - 1)
    # Column (i, j) is vertex j * w + i; the diagonal with the smaller height step splits a cell.
    v00, v10, v01, v11 = cj * w + ci, cj * w + ci + 1, (cj + 1) * w + ci, (cj + 1) * w + ci + 1
    z = np.nan_to_num(top.ravel())
    split_a = np.abs(z[v00] - z[v11]) <= np.abs(z[v10] - z[v01])
    tri = np.concatenate(
        [
            np.where(split_a[:, None], np.stack([v00, v10, v11], 1), np.stack([v00, v10, v01], 1)),
            np.where(split_a[:, None], np.stack([v00, v11, v01], 1), np.stack([v10, v11, v01], 1)),
        ]
    )
    jj, ii = np.mgrid[0:h, 0:w]
    layers = [np.stack([ii.ravel() + 0.5, jj.ravel() + 0.5, z], 1)]
    faces = [tri]
    if kind == "solid":
        bottom = np.nan_to_num(qs.surface(unit, "bottom", occurrence=occurrence).z.ravel())
        layers.append(np.stack([ii.ravel() + 0.5, jj.ravel() + 0.5, bottom], 1))
        n = h * w
        faces.append(tri[:, ::-1] + n)  # the bottom, facing down
        # Walls under every border edge of the covered cells, facing out of the unit.
        covered = np.zeros((h - 1, w - 1), dtype=bool)
        covered.ravel()[cells] = True
        padded = np.pad(covered, 1)
        walls = []
        for di, dj, a, b in ((0, -1, v00, v10), (1, 0, v10, v11), (0, 1, v11, v01), (-1, 0, v01, v00)):
            out = ~padded[cj + 1 + dj, ci + 1 + di]
            a, b = a[out], b[out]  # the edge a -> b runs counter-clockwise around its cell
            walls += [np.stack([a, a + n, b + n], 1), np.stack([a, b + n, b], 1)]
        faces += walls
    points = np.concatenate(layers)
    m = _affine(qs)
    world = points @ m[:3, :3].T + m[:3, 3]
    tris = np.concatenate(faces)
    if np.linalg.det(m[:3, :3]) < 0:  # a mirroring georeference (a depth axis) flips the faces
        tris = tris[:, ::-1]
    poly = pv.PolyData(world, np.hstack([np.full((len(tris), 1), 3), tris]).astype(np.int64).ravel())
    poly = poly.clean(point_merging=False)  # drops the points of absent columns
    poly.point_data["elevation" if qs.georef is None or qs.georef.vertical == "up" else "depth"] = poly.points[:, 2]
    value = qs.unit_value(unit)
    names = {a.value: a.name for a in qs.attributes}
    poly.field_data["unit_value"] = np.array([value], dtype=np.int64)
    poly.field_data["unit_name"] = np.array([names.get(value, "")], dtype=str)
    _units_field_data(qs, poly)
    return poly


def to_pyvista(
    qs: QuadStack,
    unit: int | str | None = None,
    *,
    kind: Literal["volume", "surface", "solid"] | None = None,
    which: Literal["top", "bottom"] = "top",
    occurrence: Literal["envelope", "upper", "lower"] = "envelope",
    threads: int = 0,
    mask_nodata: bool = True,
) -> Any:
    """The volume, or a unit's surface or solid, as a PyVista (VTK) dataset in world
    coordinates (voxel units without a georeference); ``.save("x.vti")`` etc. write
    VTK's formats. Needs pyvista.

    Without ``unit`` (``kind="volume"``): a ``pyvista.ImageData`` with one cell per
    voxel, the values as cell data named after the variable, origin, spacing and
    direction matrix from the georeference; nodata cells are blanked (VTK's hidden-cell
    ghost array) unless ``mask_nodata=False``; field data ``nodata``, ``unit_values``,
    ``unit_names``, ``unit_colors``, ``epsg`` and ``crs_wkt``. With ``unit`` (a value or
    a unit name): a ``pyvista.PolyData`` of its top (``which="bottom"``: its bottom,
    ``kind="surface"``, the default) or of its closed solid (``kind="solid"``: top,
    bottom and walls, normals outward), vertices at the column centres on the true
    surface, two triangles per cell of four present columns, as ``qs mesh`` writes
    at full resolution (vertices where the footprint touches itself diagonally are
    not split, so that is not a 2-manifold there); point data ``elevation`` (or
    ``depth``)."""
    if kind is None:
        kind = "volume" if unit is None else "surface"
    if kind not in ("volume", "surface", "solid"):
        raise InvalidArgumentError(f"kind must be 'volume', 'surface' or 'solid' (got {kind!r})")
    if which not in ("top", "bottom"):
        raise InvalidArgumentError(f"which must be 'top' or 'bottom' (got {which!r})")
    if kind == "volume":
        if unit is not None:
            raise InvalidArgumentError("kind='volume' takes no unit: the ImageData holds every unit")
        return _volume(qs, threads, mask_nodata)
    if unit is None:
        raise InvalidArgumentError(f"kind={kind!r} needs a unit (a value or a unit name)")
    return _unit_mesh(qs, unit, kind, which, occurrence)
