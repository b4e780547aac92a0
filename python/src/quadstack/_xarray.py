"""xarray conversions: DataArray <-> QuadStack with coordinates and CRS.

The CRS travels the way rioxarray and CF write it: a scalar ``spatial_ref`` coordinate
whose attributes hold ``crs_wkt`` and ``spatial_ref`` (the WKT) and ``GeoTransform``
(GDAL's, of the x/y grid), the variable's ``grid_mapping`` naming it, and ``epsg``. Units
(the attribute table) travel as CF ``flag_values`` / ``flag_meanings``; quantised scalar
fields as CF ``scale_factor`` / ``add_offset``; the vertical as the z coordinate's
``positive`` ("up" or "down").

Nodata: :func:`to_xarray` masks it by default, as ``xr.open_dataset`` decodes CF data:
the values are floats with NaN where the volume holds its nodata value, and
``.encoding`` keeps ``_FillValue`` (the nodata value) and ``dtype`` (the volume's), so
``to_netcdf`` writes the integers back and ``xr.open_dataset`` reads NaN again.
``mask_nodata=False`` gives the stored integers with ``_FillValue`` as an attribute (the
CF-encoded form, as ``xr.open_dataset(mask_and_scale=False)`` returns it).
:func:`from_xarray` takes either: NaN (and ``_FillValue`` / ``missing_value``) become
nodata, float class values must be whole numbers, signed and wider integers are stored
in the smallest unsigned dtype (uint8, uint16, uint32) that holds the values and nodata.

Coordinates are voxel centres. A DataArray's 1D coordinates must be evenly spaced to
become a georeference; x and y may decrease (north-up rasters), z is flipped when needed
so that voxel k grows upwards, as QuadStack's layering axis does.
"""

from __future__ import annotations

import re
import warnings
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ._core import Georeference
from ._errors import DtypeError, InvalidArgumentError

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


def _grid_mapping_attrs(da: Any, variables: Any) -> dict[str, Any]:
    """The attributes of da's CF grid mapping variable (named by ``grid_mapping`` in its
    attributes or ``.encoding``, else "spatial_ref" or "crs"), looked up in its coordinates
    and in ``variables`` (a Dataset's variables), merged under da's own attributes."""
    attrs: dict[str, Any] = dict(da.attrs)
    named = attrs.get("grid_mapping") or da.encoding.get("grid_mapping")
    for gm in [named] if named else ["spatial_ref", "crs"]:
        var = da.coords[gm] if gm in da.coords else variables[gm] if variables is not None and gm in variables else None
        if var is not None:
            return {**dict(var.attrs), **attrs}
    return attrs


def _rio_crs(da: Any) -> tuple[int, str]:
    """(EPSG code, WKT) of ``da.rio.crs`` where rioxarray is installed and finds one."""
    try:
        import rioxarray  # noqa: F401
    except ImportError:
        return 0, ""
    try:
        crs = da.rio.crs
    except Exception:  # noqa: BLE001 - rioxarray raises for arrays it cannot interpret
        return 0, ""
    if crs is None:
        return 0, ""
    return int(crs.to_epsg() or 0), str(crs.to_wkt())


def _crs_of(da: Any, variables: Any = None) -> tuple[int, str]:
    """(EPSG code, WKT) from the attributes rioxarray and CF use, else ``da.rio.crs``."""
    attrs = _grid_mapping_attrs(da, variables)
    if not any(k in attrs for k in ("crs_wkt", "spatial_ref", "epsg", "epsg_code", "crs")):
        return _rio_crs(da)
    wkt = str(attrs.get("crs_wkt") or attrs.get("spatial_ref") or "")
    epsg = 0
    for key in ("epsg", "epsg_code", "crs"):
        v = attrs.get(key)
        if v is None:
            continue
        if isinstance(v, (float, np.floating, np.ndarray)) and np.size(v) == 1:
            f = float(np.asarray(v).ravel()[0])  # epsg_code = 28992. (a double, as some writers store it)
            v = int(f) if np.isfinite(f) and f == int(f) else v
        m = re.fullmatch(r"\s*(?:epsg:)?\s*(\d+)\s*", str(v), re.IGNORECASE)
        if m:
            epsg = int(m.group(1))
            break
    if not epsg and wkt:
        # The CRS's own identifier is the last one in WKT1 (AUTHORITY) and WKT2 (ID).
        ids = re.findall(r'(?:AUTHORITY|ID)\[\s*"EPSG"\s*,\s*"?(\d+)"?\s*\]', wkt, re.IGNORECASE)
        epsg = int(ids[-1]) if ids else 0
    return epsg, wkt


def _pick_variable(ds: Any, variable: str | None) -> Any:
    """The DataArray of a Dataset's 3D variable ``variable`` (None: its only one)."""
    three_d = [str(n) for n, v in ds.data_vars.items() if v.ndim == 3]
    if variable is None:
        if len(three_d) != 1:
            raise InvalidArgumentError(
                f"the Dataset has {len(three_d)} 3D variables ({', '.join(three_d) or 'none'}): "
                "name one, e.g. from_xarray(ds, 'strat')"
            )
        variable = three_d[0]
    if variable not in ds.data_vars:
        raise InvalidArgumentError(f"variable {variable!r} not in the Dataset (3D variables: {', '.join(three_d) or 'none'})")
    return ds[variable]


def from_xarray(
    obj: xarray.DataArray | xarray.Dataset,
    variable: str | None = None,
    *,
    dims: tuple[str, str, str] | None = None,
    vars: Sequence[str] | None = None,  # noqa: A002 - the name users write
    **kwargs: Any,
) -> QuadStack:
    """Builds a QuadStack from a 3D xarray.DataArray, or a variable of an xarray.Dataset
    (``variable``: its name; None for a Dataset's only 3D variable), e.g. what
    ``xr.open_dataset`` returns for a GeoTOP-like NetCDF file.

    Values: unsigned integers as they are; NaN (CF-decoded data) and the ``_FillValue`` /
    ``missing_value`` become nodata; floats must hold whole numbers (or pass ``quantize``
    for a scalar field); signed or wider integers go into the smallest of uint8, uint16
    and uint32 that holds the values and nodata (DtypeError for negative class values or
    values above 2**32 - 1). Nodata is the fill value where it fits, else the dtype's
    maximum.

    CRS: from the grid mapping variable named by ``grid_mapping`` (attributes or
    ``.encoding``), looked up in the coordinates and in the Dataset's variables
    (``crs_wkt``, ``spatial_ref``, ``epsg_code``), else ``da.rio.crs`` where rioxarray is
    installed; a UserWarning says when an array with x/y coordinates has none.

    The z, y and x dimensions are recognised by name (z/depth/elevation/level..., y/
    northing/lat..., x/easting/lon...) or by a coordinate's CF ``axis`` attribute, or
    given as ``dims=(z, y, x)``. Evenly spaced 1D coordinates (voxel centres) and the CRS
    (see the module doc) become the georeference; ``flag_values``/``flag_meanings``
    become the attribute table, ``_FillValue`` / ``nodata`` the nodata value. A z
    coordinate named "depth" or with ``positive="down"`` is a depth axis. Other keyword
    arguments go to :func:`quadstack.from_array` (e.g. ``quantize`` for float data).

    Several variables: a Dataset with more than one 3D variable (and no ``variable``), or
    ``vars=[...]`` naming some, gives one QuadStack of several variables on one grid
    (:attr:`QuadStack.variables`; :meth:`QuadStack.save` writes them into one .qs file),
    each built as above, with its ``units`` attribute; ``quantize`` may then be a dict of
    the float variables' ``(add_offset, step)``, kept as their Scale_Factor and Add_Offset.
    Every variable must have the first one's dims (InvalidArgumentError naming it)."""
    xr = _require_xarray()
    from ._api import combine_variables, from_array

    if isinstance(obj, xr.Dataset) and variable is None:
        names = list(vars) if vars is not None else [str(n) for n, v in obj.data_vars.items() if v.ndim == 3]
        if len(names) > 1 or vars is not None:
            if not names:
                raise InvalidArgumentError("vars=[] names no variable")
            first = _pick_variable(obj, names[0])
            for n in names[1:]:
                da = _pick_variable(obj, n)
                if dict(da.sizes) != dict(first.sizes):
                    raise InvalidArgumentError(
                        f"variable {n!r} has dims {dict(da.sizes)}, not those of {names[0]!r} ({dict(first.sizes)}): "
                        "the variables of a file share one grid"
                    )
            # quantize= may name the float variables: {"kans_zand": (add_offset, step)}.
            quant = kwargs.pop("quantize", None)
            built = []
            for n in names:
                kw = dict(kwargs)
                q = quant.get(n) if isinstance(quant, dict) else quant
                if q is not None:
                    kw["quantize"] = q
                built.append((n, from_xarray(obj, n, dims=dims, **kw)))
            units = {n: str(obj[n].attrs.get("units", "")) for n in names}
            return combine_variables(built, units)
    elif vars is not None:
        raise InvalidArgumentError("vars= picks variables of an xarray.Dataset (without variable=)")

    variables = None
    if isinstance(obj, xr.Dataset):
        variables = obj.variables
        da = _pick_variable(obj, variable)
    elif isinstance(obj, xr.DataArray):
        if variable is not None and obj.name != variable:
            raise InvalidArgumentError(f"variable={variable!r} names a Dataset variable; this DataArray is {obj.name!r}")
        da = obj
    else:
        raise InvalidArgumentError(f"from_xarray takes an xarray.DataArray or Dataset (got {type(obj).__name__})")
    enc = da.encoding
    if "quantize" not in kwargs and da.dtype.kind == "f" and ("scale_factor" in enc or "add_offset" in enc):
        # CF-decoded packed data (e.g. to_xarray of a quantized volume): packed again alike.
        kwargs["quantize"] = (float(enc.get("add_offset", 0.0)), float(enc.get("scale_factor", 1.0)))
    values, kwargs = xarray_inputs(da, dims=dims, kwargs=kwargs, variables=variables)
    if "quantize" not in kwargs:
        values, nodata = _class_values(np.asarray(values), kwargs.get("nodata"), _fill_values(da), str(da.name))
        kwargs["nodata"] = nodata
    meta = dict(kwargs.pop("metadata", None) or {})
    source = {"format": "xarray", "dtype": str(da.dtype)}
    if da.name is not None:
        source["variable"] = str(da.name)
    if variables is not None and obj.attrs:
        source["global_attributes"] = {str(k): _jsonable(v) for k, v in obj.attrs.items()}
    meta.setdefault("source", source)
    return from_array(values, axis_order="zyx", metadata=meta, **kwargs)


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v if isinstance(v, (str, int, float, bool, list, type(None))) else str(v)


def _fill_values(da: Any) -> list[float]:
    """The CF missing-data markers of a DataArray (attributes or, once decoded, .encoding)."""
    out = []
    for key in ("_FillValue", "missing_value", "nodata"):
        for src in (da.attrs, da.encoding):
            v = src.get(key)
            if v is not None:
                out.extend(float(x) for x in np.atleast_1d(v))
    return out


_UINTS = (np.uint8, np.uint16, np.uint32)


def _class_values(a: np.ndarray, nodata: int | None, fills: list[float], name: str) -> tuple[np.ndarray, int | None]:
    """Class values as the smallest unsigned dtype QuadStack stores, and the nodata value:
    NaN and the fill values are nodata (stored as the first fill value that fits, else as
    the dtype's maximum)."""
    if a.dtype in (np.dtype(t) for t in _UINTS) and not fills:
        return a, nodata
    if a.dtype.kind not in "biuf":
        raise DtypeError(f"variable {name!r} has dtype {a.dtype}: QuadStack stores unsigned integer class values")
    missing = np.isnan(a) if a.dtype.kind == "f" else np.zeros(a.shape, bool)
    for f in fills:
        if np.isfinite(f):
            missing |= a == f
    if nodata is not None:
        missing |= a == nodata
    valid = a[~missing]
    if valid.size:
        lo, hi = valid.min(), valid.max()
        if lo < 0:
            raise DtypeError(
                f"variable {name!r} holds negative class values (minimum {lo}): QuadStack stores values >= 0 "
                "(declare the value as _FillValue if it means no data)"
            )
        if hi > 0xFFFFFFFF:
            raise DtypeError(f"variable {name!r} holds values up to {hi}: above the uint32 maximum 4294967295")
        if a.dtype.kind == "f" and not np.all(valid == np.floor(valid)):
            bad = valid[valid != np.floor(valid)][0]
            raise DtypeError(
                f"variable {name!r} holds the non-integral value {bad}: class values must be whole numbers "
                "(pass quantize= for a scalar field)"
            )
        top = int(hi)
    else:
        top = 0
    if missing.any() and nodata is None:
        whole = [int(f) for f in fills if np.isfinite(f) and f >= 0 and f == int(f) and f <= 0xFFFFFFFF]
        nodata = whole[0] if whole else None
        if nodata is None or (valid.size and np.any(valid == nodata)):
            dtype = next(t for t in _UINTS if top < np.iinfo(t).max) if top < 0xFFFFFFFF else None
            if dtype is None:
                raise DtypeError(f"variable {name!r} uses every uint32 value: no value is left for nodata")
            nodata = int(np.iinfo(dtype).max)
    need = max(top, nodata if nodata is not None else 0)
    dtype = next(t for t in _UINTS if need <= np.iinfo(t).max)
    out = np.where(missing, nodata if nodata is not None else 0, a).astype(dtype) if missing.any() else a.astype(dtype)
    return out, nodata


def xarray_inputs(
    da: Any, *, dims: tuple[str, str, str] | None, kwargs: dict[str, Any], variables: Any = None
) -> tuple[Any, dict[str, Any]]:
    """The (z, y, x) values of a 3D DataArray (as lazy as its data: a dask array stays
    one) with z growing upwards, and the from_array keywords its coordinates and
    attributes give (georeference, attribute table, nodata). ``variables``: those of the
    Dataset the array came from, where its grid mapping variable may be."""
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
    epsg, wkt = _crs_of(da, variables)
    voxel_index = xd in da.coords and str(da.coords[xd].attrs.get("long_name", "")).startswith("voxel index")
    if (sx or sy) and not (epsg or wkt) and not voxel_index:
        warnings.warn(
            f"from_xarray: {da.name or 'the DataArray'!s} has x/y coordinates but no CRS (no grid_mapping variable "
            "with crs_wkt / spatial_ref / epsg_code, no rio.crs): the georeference has no CRS",
            UserWarning,
            stacklevel=3,
        )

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
            if v is not None and np.isfinite(v) and float(v) >= 0 and float(v) == int(v) and float(v) <= 0xFFFFFFFF:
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


def variable_name(qs: QuadStack) -> str:
    """The name of the variable the volume came from (a NetCDF import's, or a DataArray's
    given to from_xarray; in a file of several variables, the variable's own), else
    "quadstack"."""
    if qs.name:
        return qs.name
    m = qs.metadata
    src = m.get("source") if isinstance(m, dict) else None
    if isinstance(src, dict):
        layout = src.get("layout")
        for name in (layout.get("variable") if isinstance(layout, dict) else None, src.get("variable")):
            if isinstance(name, str) and name:
                return name
    return "quadstack"


def to_xarray(
    qs: QuadStack, *, threads: int = 0, chunks: Any = None, data: Any = None, mask_nodata: bool = True
) -> xarray.DataArray:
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
        # The CF grid mapping through PROJ (crs_wkt and spatial_ref also for an EPSG-only
        # georeference), which rioxarray reads as rio.crs; an EPSG code PROJ does not
        # know keeps the code (and any WKT) only.
        ref: dict[str, Any] = {}
        try:
            ref.update(g.grid_mapping())
        except Exception:  # noqa: BLE001 - UnsupportedError / ParseError from PROJ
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
    quant = qs.quantization
    name = variable_name(qs)
    if not mask_nodata or (qs.nodata is None and quant is None):
        if qs.nodata is not None:
            attrs["_FillValue"] = qs.nodata
        if quant is not None:
            attrs["add_offset"], attrs["scale_factor"] = quant
        return xr.DataArray(data, dims=("z", "y", "x"), coords=coords, attrs=attrs, name=name)
    # Decoded as xr.open_dataset decodes CF: NaN for nodata, quantized values scaled; the
    # encoding writes the stored integers back.
    da = xr.DataArray(data, dims=("z", "y", "x"), coords=coords, attrs=attrs, name=name)
    encoding: dict[str, Any] = {"dtype": np.dtype(qs.dtype)}
    if qs.nodata is not None:
        da = da.where(da != qs.nodata)
        encoding["_FillValue"] = qs.nodata
    if quant is not None:
        da = da * quant[1] + quant[0]
        encoding["add_offset"], encoding["scale_factor"] = quant
    da.attrs = attrs
    da.encoding = encoding
    return da
