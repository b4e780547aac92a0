"""xarray conversions: DataArray <-> QuadStack with coordinates and CRS.

The CRS travels the way rioxarray and CF write it: a scalar ``spatial_ref`` coordinate
whose attributes hold ``crs_wkt`` and ``spatial_ref`` (the WKT) and ``GeoTransform``
(GDAL's, of the x/y grid), the variable's ``grid_mapping`` naming it, and ``epsg``. Units
(the attribute table) travel as CF ``flag_values`` / ``flag_meanings``; quantised scalar
fields as CF ``scale_factor`` / ``add_offset``; the vertical as the z coordinate's
``positive`` ("up" or "down").

Coordinates are voxel centres. A DataArray's 1D coordinates must be evenly spaced to
become a georeference; x and y may decrease (north-up rasters), z is flipped when needed
so that voxel k grows upwards, as QuadStack's layering axis does.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

import numpy as np

from ._core import Georeference
from ._errors import InvalidArgumentError

if TYPE_CHECKING:  # pragma: no cover
    import xarray

    from ._api import QuadStack

__all__ = ["from_xarray", "to_xarray"]

_AXIS_NAMES = {
    "z": ("z", "depth", "elevation", "height", "level", "lev", "altitude", "k"),
    "y": ("y", "northing", "lat", "latitude", "row", "j"),
    "x": ("x", "easting", "lon", "longitude", "col", "column", "i"),
}


def _require_xarray() -> Any:
    try:
        import xarray
    except ImportError as e:  # pragma: no cover - exercised only without xarray
        raise ImportError("quadstack's xarray conversions need xarray: pip install xarray") from e
    return xarray


def _axis_dims(da: Any, dims: tuple[str, str, str] | None) -> tuple[str, str, str]:
    """The names of da's z, y and x dimensions."""
    if dims is not None:
        if sorted(dims) != sorted(da.dims):
            raise InvalidArgumentError(f"dims={dims!r} must name the DataArray's dimensions {tuple(da.dims)} as (z, y, x)")
        return tuple(dims)  # type: ignore[return-value]
    found: dict[str, str] = {}
    for name in da.dims:
        axis = None
        if name in da.coords:
            cf_axis = str(da.coords[name].attrs.get("axis", "")).lower()
            axis = cf_axis if cf_axis in ("x", "y", "z") else None
        if axis is None:
            axis = next((a for a, names in _AXIS_NAMES.items() if str(name).lower() in names), None)
        if axis is None or axis in found:
            raise InvalidArgumentError(
                f"cannot tell which of the dimensions {tuple(da.dims)} are z, y and x: pass dims=(z, y, x)"
            )
        found[axis] = name
    return found["z"], found["y"], found["x"]


def _spacing(c: np.ndarray, name: str) -> tuple[float, float] | None:
    """(first centre, signed step) of an evenly spaced 1D coordinate, None for one value."""
    c = np.asarray(c, dtype=np.float64)
    if c.size < 2:
        return None
    steps = np.diff(c)
    step = float(steps.mean())
    if step == 0 or not np.allclose(steps, step, rtol=1e-6, atol=abs(step) * 1e-9):
        raise InvalidArgumentError(f"coordinate {name!r} is not evenly spaced: a QuadStack georeference is affine")
    return float(c[0]), step


def _crs_of(da: Any) -> tuple[int, str]:
    """(EPSG code, WKT) from the attributes rioxarray and CF use."""
    attrs: dict[str, Any] = dict(da.attrs)
    gm = attrs.get("grid_mapping", "spatial_ref")
    if gm in da.coords:
        attrs = {**dict(da.coords[gm].attrs), **attrs}
    wkt = str(attrs.get("crs_wkt") or attrs.get("spatial_ref") or "")
    epsg = 0
    for key in ("epsg", "epsg_code", "crs"):
        v = attrs.get(key)
        if v is None:
            continue
        m = re.fullmatch(r"\s*(?:epsg:)?\s*(\d+)\s*", str(v), re.IGNORECASE)
        if m:
            epsg = int(m.group(1))
            break
    if not epsg and wkt:
        # The CRS's own identifier is the last one in WKT1 (AUTHORITY) and WKT2 (ID).
        ids = re.findall(r'(?:AUTHORITY|ID)\[\s*"EPSG"\s*,\s*"?(\d+)"?\s*\]', wkt, re.IGNORECASE)
        epsg = int(ids[-1]) if ids else 0
    return epsg, wkt


def from_xarray(da: xarray.DataArray, *, dims: tuple[str, str, str] | None = None, **kwargs: Any) -> QuadStack:
    """Builds a QuadStack from a 3D xarray.DataArray.

    The z, y and x dimensions are recognised by name (z/depth/elevation/level..., y/
    northing/lat..., x/easting/lon...) or by a coordinate's CF ``axis`` attribute, or
    given as ``dims=(z, y, x)``. Evenly spaced 1D coordinates (voxel centres) and the CRS
    (see the module doc) become the georeference; ``flag_values``/``flag_meanings``
    become the attribute table, ``_FillValue`` / ``nodata`` the nodata value. A z
    coordinate named "depth" or with ``positive="down"`` is a depth axis. Other keyword
    arguments go to :func:`quadstack.from_array` (e.g. ``quantize`` for float data)."""
    _require_xarray()
    from ._api import from_array

    values, kwargs = xarray_inputs(da, dims=dims, kwargs=kwargs)
    return from_array(np.asarray(values), axis_order="zyx", **kwargs)


def xarray_inputs(da: Any, *, dims: tuple[str, str, str] | None, kwargs: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
    """The (z, y, x) values of a 3D DataArray (as lazy as its data: a dask array stays
    one) with z growing upwards, and the from_array keywords its coordinates and
    attributes give (georeference, attribute table, nodata)."""
    if da.ndim != 3:
        raise InvalidArgumentError(f"from_xarray needs a 3D DataArray, got dims {tuple(da.dims)}")
    zd, yd, xd = _axis_dims(da, dims)
    da = da.transpose(zd, yd, xd)
    values = da.data

    zc = da.coords[zd] if zd in da.coords else None
    positive = str(zc.attrs.get("positive", "")).lower() if zc is not None else ""
    vertical = "down" if positive == "down" or (positive != "up" and str(zd).lower() == "depth") else "up"
    sz = _spacing(zc.values, zd) if zc is not None else None
    # k must grow upwards: elevations increasing, depths decreasing along the z axis.
    if sz is not None and ((vertical == "up") != (sz[1] > 0)):
        values = values[::-1]
        sz = (sz[0] + sz[1] * (values.shape[0] - 1), -sz[1])
    sy = _spacing(da.coords[yd].values, yd) if yd in da.coords else None
    sx = _spacing(da.coords[xd].values, xd) if xd in da.coords else None
    epsg, wkt = _crs_of(da)

    georef = None
    if sx or sy or sz or epsg or wkt:
        m = np.eye(4)
        for row, s in enumerate((sx, sy, sz)):
            first, step = s if s is not None else (0.5, 1.0)
            m[row, row] = step
            m[row, 3] = first - step / 2  # the corner of voxel 0
        stored = np.asarray(da.attrs.get("voxel_to_crs", []), dtype=np.float64)
        if stored.size == 16 and np.allclose(stored.reshape(4, 4), m, rtol=1e-9, atol=1e-9):
            m = stored.reshape(4, 4)  # the exact matrix this DataArray was written with
        unit = str(zc.attrs.get("units", "metre")) if zc is not None else "metre"
        georef = Georeference(m, epsg=epsg, wkt=wkt, vertical=vertical, linear_unit=unit if unit != "m" else "metre")
        if zc is not None and zc.attrs.get("vertical_datum"):
            georef.vertical_datum = str(zc.attrs["vertical_datum"])
    kwargs.setdefault("georef", georef)

    attrs = dict(da.attrs)
    if "attributes" not in kwargs and "flag_values" in attrs:
        flags = np.atleast_1d(attrs["flag_values"]).tolist()
        meanings = str(attrs.get("flag_meanings", "")).split()
        kwargs["attributes"] = {int(v): (meanings[i] if i < len(meanings) else "") for i, v in enumerate(flags)}
    if "nodata" not in kwargs:
        for key in ("_FillValue", "nodata", "missing_value"):
            v = attrs.get(key, da.encoding.get(key))
            if v is not None and np.isfinite(v) and float(v) >= 0 and float(v) == int(v):
                kwargs["nodata"] = int(v)
                break
    return values, kwargs


def _is_axis_aligned(m: np.ndarray) -> bool:
    return bool(np.all(m[:3, :3][~np.eye(3, dtype=bool)] == 0))


def default_chunks(shape: tuple[int, int, int]) -> dict[str, int]:
    """Chunks of the lazy arrays: whole columns (the full depth) of 256 x 256."""
    d, h, w = shape
    return {"z": d, "y": min(h, 256), "x": min(w, 256)}


def _dask_chunks(shape: tuple[int, int, int], chunks: Any) -> Any:
    if isinstance(chunks, dict) or chunks == "auto":
        c = default_chunks(shape)
        for k, v in (chunks.items() if isinstance(chunks, dict) else ()):
            if k not in c:
                raise ValueError(f"chunks: unknown dimension {k!r} (expected 'z', 'y', 'x')")
            c[k] = shape["zyx".index(k)] if v in (-1, None) else int(v)
        return (c["z"], c["y"], c["x"])
    return chunks


def lazy_array(source: Any, shape: tuple[int, int, int], dtype: Any, chunks: Any, name: str) -> Any:
    """A dask array over an object with numpy-style basic slicing (``source[z0:z1, ...]``):
    each chunk is one box decode, run where the chunk is computed."""
    try:
        import dask.array as dsa
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("chunks= needs dask (pip install dask)") from e
    return dsa.from_array(
        source,
        chunks=_dask_chunks(shape, chunks),
        name=name,
        lock=False,
        asarray=True,
        meta=np.empty((0, 0, 0), dtype=dtype),
    )


def to_xarray(qs: QuadStack, *, threads: int = 0, chunks: Any = None, data: Any = None) -> xarray.DataArray:
    """See :meth:`quadstack.QuadStack.to_xarray`. ``data`` (for the xarray backend)
    replaces the values with a lazily indexed array."""
    xr = _require_xarray()
    if data is not None:
        pass
    elif chunks is None:
        data = qs.to_array(threads=threads)
    else:
        import uuid

        data = lazy_array(qs, qs.shape, qs.dtype, chunks, "quadstack-" + uuid.uuid4().hex)
    d, h, w = qs.shape
    coords: dict[str, Any] = {}
    attrs: dict[str, Any] = {}
    g = qs.georef
    if g is not None and _is_axis_aligned(g.voxel_to_crs):
        m = g.voxel_to_crs
        for name, n, row in (("x", w, 0), ("y", h, 1), ("z", d, 2)):
            coords[name] = xr.Variable(name, m[row, 3] + (np.arange(n) + 0.5) * m[row, row])
        coords["z"].attrs.update({"axis": "Z", "positive": g.vertical, "units": g.linear_unit})
        if g.vertical_datum:
            coords["z"].attrs["vertical_datum"] = g.vertical_datum
        coords["x"].attrs["axis"] = "X"
        coords["y"].attrs["axis"] = "Y"
    else:
        for name, n in (("x", w), ("y", h), ("z", d)):
            coords[name] = xr.Variable(name, np.arange(n), {"long_name": f"voxel index {name}"})
    if g is not None:
        attrs["voxel_to_crs"] = g.voxel_to_crs.ravel().tolist()
        ref: dict[str, Any] = {}
        if g.wkt:
            ref["crs_wkt"] = g.wkt
            ref["spatial_ref"] = g.wkt
        if g.epsg:
            ref["epsg"] = g.epsg
            attrs["epsg"] = g.epsg
        try:
            ref["GeoTransform"] = " ".join(repr(float(v) + 0.0) for v in g.geotransform())  # no "-0.0"
        except Exception:  # noqa: BLE001 - a rotated-in-z map has no 2D geotransform
            pass
        coords["spatial_ref"] = xr.Variable((), 0, ref)
        attrs["grid_mapping"] = "spatial_ref"
        if g.wkt:
            attrs["crs_wkt"] = g.wkt
    entries = qs.attributes
    if entries:
        attrs["flag_values"] = np.array([a.value for a in entries], dtype=qs.dtype)
        attrs["flag_meanings"] = " ".join(re.sub(r"\s+", "_", a.name) or f"value_{a.value}" for a in entries)
    if qs.nodata is not None:
        attrs["_FillValue"] = qs.nodata
    quant = qs.quantization
    if quant is not None:
        attrs["add_offset"], attrs["scale_factor"] = quant
    return xr.DataArray(data, dims=("z", "y", "x"), coords=coords, attrs=attrs, name="quadstack")
