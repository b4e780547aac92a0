"""The QuadStack class and the functions that make one (numpy in, numpy out).

Axis conventions. A QuadStack is indexed like the numpy array it came from in the
default ``axis_order="zyx"``: ``qs[z, y, x]``, shape ``(d, h, w)``, x fastest in memory,
z the layering axis pointing up (z = 0 is the bottom). Point lists are different: every
(N, 3) array of points, in every frame, holds ``(x, y, z)`` columns (voxel indices, CRS
X/Y/Z, or longitude/latitude/height), so ``qs.sample(p)`` equals
``a[p[:, 2], p[:, 1], p[:, 0]]``.

Frames (``coords=``): ``"voxel"`` continuous voxel coordinates (a point lies in the voxel
whose unit cube contains it; integer points are voxel indices), ``"world"`` the
georeference's CRS, ``"lonlat"`` WGS84 longitude/latitude in degrees and the CRS's
vertical for the height.
"""

from __future__ import annotations

import datetime
import json
import os
import stat
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, Mapping, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _core
from ._core import Attribute, Georeference
from ._errors import (
    DtypeError,
    InvalidArgumentError,
    IoError,
    LimitExceededError,
    NotFoundError,
    OutOfRangeError,
    UnsupportedError,
)
from ._pyvista import to_pyvista as _to_pyvista  # imports pyvista only when called

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    import xarray

__all__ = ["QuadStack", "Surface", "decode_limit", "from_array", "from_bytes", "open", "set_decode_limit"]

Coords = Literal["voxel", "world", "lonlat"]
GeorefLike = Union[Georeference, Mapping[str, Any], None]
AttributesLike = Union[
    Sequence[Union[Attribute, Mapping[str, Any]]], Mapping[int, Union[str, Attribute, Mapping[str, Any]]], None
]

_DTYPES = {np.dtype(np.uint8), np.dtype(np.uint16), np.dtype(np.uint32)}


# --- argument conversion ---------------------------------------------------------------

_U32_MAX = 2**32 - 1


def _uint(name: str, value: Any, maximum: int = _U32_MAX) -> int:
    """``value`` as an int in 0..maximum, else an InvalidArgumentError (a ValueError) naming
    the argument: the C++ layer takes unsigned integers, and a negative or huge value would
    otherwise surface as nanobind's "incompatible function arguments" TypeError."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InvalidArgumentError(f"{name} must be an integer in 0..{maximum} (got {value!r})")
    v = int(value)
    if not 0 <= v <= maximum:
        raise InvalidArgumentError(f"{name} must be an integer in 0..{maximum} (got {v})")
    return v


def _check_attributes(attrs: list[Attribute], dtype: np.dtype) -> list[Attribute]:
    """Attribute values must fit the dtype, as the .qs reader requires (checked here so that
    the error comes where the table is given, not at save)."""
    top = int(np.iinfo(dtype).max)
    for a in attrs:
        if not 0 <= a.value <= top:
            raise InvalidArgumentError(f"attribute value {a.value} does not fit the dtype {dtype} (0..{top})")
    return attrs


def _check_georef(g: Georeference | None) -> Georeference | None:
    if g is not None and not np.isfinite(np.asarray(g.voxel_to_crs)).all():
        raise InvalidArgumentError(
            "georef: Voxel_To_Crs has a non-finite entry (an origin, spacing or rotation of NaN or infinity)"
        )
    return g


def _axis_permutation(axis_order: str) -> tuple[int, int, int]:
    """The transpose that turns an array in ``axis_order`` into (z, y, x)."""
    order = str(axis_order).lower()
    if sorted(order) != ["x", "y", "z"]:
        raise InvalidArgumentError(f"axis_order must be a permutation of 'xyz', e.g. 'zyx' or 'xyz' (got {axis_order!r})")
    return order.index("z"), order.index("y"), order.index("x")


def _as_georef(g: GeorefLike) -> Georeference | None:
    """A Georeference from a Georeference, None, or a dict with either ``voxel_to_crs`` or
    ``origin`` + ``spacing`` (+ ``rotation``), and optionally ``epsg``, ``wkt``,
    ``vertical``, ``vertical_datum``, ``linear_unit``."""
    if g is None or isinstance(g, Georeference):
        return g
    if not isinstance(g, Mapping):
        raise InvalidArgumentError(f"georef must be a quadstack.Georeference, a dict or None (got {type(g).__name__})")
    d = dict(g)
    known = {"voxel_to_crs", "origin", "spacing", "rotation", "epsg", "wkt", "vertical", "vertical_datum", "linear_unit"}
    unknown = set(d) - known
    if unknown:
        raise InvalidArgumentError(f"unknown georef keys {sorted(unknown)} (known: {sorted(known)})")
    common = {k: d[k] for k in ("epsg", "wkt", "vertical", "vertical_datum") if k in d and d[k] is not None}
    if "origin" in d or "spacing" in d:
        if "voxel_to_crs" in d:
            raise InvalidArgumentError("georef takes voxel_to_crs or origin + spacing, not both")
        if "origin" not in d or "spacing" not in d:
            raise InvalidArgumentError("georef needs both origin and spacing")
        out = Georeference.from_origin_spacing(
            tuple(map(float, d["origin"])), tuple(map(float, d["spacing"])), float(d.get("rotation", 0.0)), **common
        )
    else:
        m = d.get("voxel_to_crs")
        out = Georeference(
            None if m is None else np.ascontiguousarray(m, dtype=np.float64).reshape(4, 4), **common
        )
    if d.get("linear_unit") is not None:
        out.linear_unit = str(d["linear_unit"])
    return out


def _as_attribute(value: int | None, a: Any) -> Attribute:
    if isinstance(a, Attribute):
        if value is not None and a.value != value:
            raise InvalidArgumentError(f"attribute for value {value} says value={a.value}")
        return a
    if isinstance(a, str):
        if value is None:
            raise InvalidArgumentError("a bare name needs its value: pass attributes as {value: name}")
        return Attribute(value, a)
    if isinstance(a, Mapping):
        d = dict(a)
        if value is not None:
            d.setdefault("value", value)
        unknown = set(d) - {"value", "name", "rgba", "properties"}
        if unknown or "value" not in d:
            raise InvalidArgumentError(f"an attribute dict has keys value, name, rgba, properties (got {sorted(d)})")
        rgba = d.get("rgba")
        return Attribute(int(d["value"]), str(d.get("name", "")), None if rgba is None else tuple(rgba), d.get("properties"))
    raise InvalidArgumentError(f"cannot make an attribute from {type(a).__name__}")


def _as_attributes(attrs: AttributesLike) -> list[Attribute]:
    """Attribute entries from a list of Attribute / dict, or a {value: name | Attribute | dict} mapping."""
    if attrs is None:
        return []
    if isinstance(attrs, Mapping):
        return [_as_attribute(int(v), a) for v, a in attrs.items()]
    return [_as_attribute(None, a) for a in attrs]


def _dtype_error(dtype: np.dtype) -> DtypeError:
    return DtypeError(
        f"cannot take a {dtype} array: QuadStack stores uint8, uint16 or uint32 values; convert it "
        f"(e.g. a.astype(np.uint16) for non-negative integers) or pass quantize=STEP or (OFFSET, STEP) for a scalar field"
    )


def _quantize(a: np.ndarray, quantize: Any, nodata: int | None) -> tuple[np.ndarray, int | None, dict[str, float]]:
    """Values round((a - offset) / step) in the smallest unsigned dtype that holds them;
    NaN and infinities become nodata (the dtype's maximum unless given)."""
    if np.ndim(quantize) == 0:
        offset, step = 0.0, float(quantize)
    else:
        if len(quantize) != 2:
            raise InvalidArgumentError(f"quantize must be STEP or (OFFSET, STEP) (got {quantize!r})")
        offset, step = float(quantize[0]), float(quantize[1])
    if not (step > 0 and np.isfinite(step) and np.isfinite(offset)):
        raise InvalidArgumentError(f"quantize needs a finite offset and a positive step (got offset {offset}, step {step})")
    q = np.rint((a.astype(np.float64, copy=False) - offset) / step)
    finite = np.isfinite(q)
    has_missing = not bool(finite.all())
    if not finite.any():
        raise InvalidArgumentError("quantize: the array holds no finite value")
    lo, hi = float(q[finite].min()), float(q[finite].max())
    if lo < 0:
        raise InvalidArgumentError(
            f"quantize: values go down to {offset + lo * step:g}, below the offset {offset:g}: choose offset <= the minimum"
        )
    need = hi + (1 if has_missing and nodata is None else 0)
    if nodata is not None:
        need = max(need, nodata)
    for dt in (np.uint8, np.uint16, np.uint32):
        if need <= np.iinfo(dt).max:
            break
    else:
        raise InvalidArgumentError(f"quantize: {hi:.0f} levels do not fit 32 bits; use a larger step")
    if has_missing and nodata is None:
        nodata = int(np.iinfo(dt).max)
    out = np.where(finite, q, nodata if nodata is not None else 0).astype(dt)
    return out, nodata, {"add_offset": offset, "scale_factor": step}


def _creation_time() -> str:
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    t = (
        datetime.datetime.fromtimestamp(int(epoch), datetime.timezone.utc)
        if epoch
        else datetime.datetime.now(datetime.timezone.utc)
    )
    return t.strftime("%Y-%m-%dT%H:%M:%SZ")


# --- construction ------------------------------------------------------------------------


_decode_limit: int = int(_core.DECODE_LIMIT_BYTES)


def decode_limit() -> int:
    """Bytes a dense decode (:meth:`QuadStack.to_array`, ``qs[...]``, ``to_xarray()``
    without ``chunks``) may allocate before it refuses with a LimitExceededError: a file
    of a few hundred bytes can declare terabytes. Default 2 GiB."""
    return _decode_limit


def set_decode_limit(nbytes: int) -> None:
    """Sets :func:`decode_limit` for this process (e.g. ``set_decode_limit(64 << 30)``).
    Larger volumes are better read lazily: ``to_xarray(chunks=...)`` or slices."""
    global _decode_limit
    if int(nbytes) <= 0:
        raise InvalidArgumentError(f"the decode limit must be positive, got {nbytes}")
    _decode_limit = int(nbytes)


def _check_decode(shape: tuple[int, ...], dtype: Any, max_bytes: int | None) -> None:
    limit = _decode_limit if max_bytes is None else int(max_bytes)
    need = int(np.prod(shape, dtype=np.uint64)) * np.dtype(dtype).itemsize
    if need > limit:
        raise LimitExceededError(
            f"decoding {'x'.join(str(n) for n in shape)} {np.dtype(dtype).name} voxels needs {need} bytes, above the "
            f"decode limit of {limit} bytes (pass max_bytes=, call quadstack.set_decode_limit(), or read lazily with "
            "to_xarray(chunks=...))"
        )


def from_array(
    a: npt.ArrayLike,
    *,
    axis_order: str = "zyx",
    codec: Literal["auto", "raw", "block", "rice", "best"] = "auto",
    max_error: int = 0,
    nodata: int | None = None,
    georef: GeorefLike = None,
    attributes: AttributesLike = None,
    block_size: int | None = None,
    min_thickness: int = 0,
    attr_tolerance: int = 0,
    merge: bool = True,
    quantize: float | tuple[float, float] | None = None,
    mipmaps: bool = True,
    threads: int = 0,
    metadata: Mapping[str, Any] | None = None,
) -> QuadStack:
    """Builds a QuadStack from a 3D numpy array.

    Args:
        a: a 3D array of uint8, uint16 or uint32 values, C or Fortran order. It is used in
            place when it already is in QuadStack's layout (x fastest): a C-order array with
            ``axis_order="zyx"`` or a Fortran-order array with ``axis_order="xyz"``;
            otherwise it is copied once into that layout. Float (or other) arrays need
            ``quantize``.
        axis_order: which axis of ``a`` is x, y and z, slowest first: ``"zyx"`` means
            ``a[z, y, x]``, ``"xyz"`` means ``a[x, y, z]``. z is the layering axis, up.
        codec: heightfield codec, ``"auto"`` (per heightfield the smallest of raw and
            block), ``"raw"``, ``"block"``, ``"rice"`` (codec 5: the file is format 1.1) or
            ``"best"`` (the smallest of all; format 1.1 where rice is chosen).
        max_error: lossy heights: every layer top moves by at most this many voxels (tops
            stay ordered); 0 is lossless (bit-exact).
        nodata: the value meaning "no data" (kept as is, reported).
        georef: a :class:`Georeference`, or a dict (see :attr:`QuadStack.georef`).
        attributes: the attribute table: a list of :class:`Attribute` or dicts, or a
            ``{value: name}`` mapping.
        block_size: block size of the block codec (4, 8 or 16; None: per heightfield).
        min_thickness: lossy: runs thinner than this many voxels fold into neighbours.
        attr_tolerance: lossy: merge attribute values within this distance.
        merge: the bottom-up merge of common intervals (off: subdivision only).
        quantize: for a scalar field (e.g. float densities): ``STEP`` or ``(OFFSET, STEP)``;
            values become ``round((a - OFFSET) / STEP)`` in the smallest unsigned dtype
            that holds them, NaN becomes nodata; the pair is stored in the metadata
            (``quantize.add_offset``, ``quantize.scale_factor``).
        mipmaps: store the min-max mipmaps (as ``qs convert`` does by default).
        threads: worker threads, 0 for all cores. The GIL is released during the build.
        metadata: extra keys for the JSON metadata section.

    Raises:
        InvalidArgumentError: not 3D, empty, a bad option (a ValueError).
        DtypeError: a dtype QuadStack cannot take (also a TypeError).
    """
    max_error = _uint("max_error", max_error)
    min_thickness = _uint("min_thickness", min_thickness)
    attr_tolerance = _uint("attr_tolerance", attr_tolerance)
    threads = _uint("threads", threads)
    if block_size is not None:
        block_size = _uint("block_size", block_size)
    if nodata is not None:
        nodata = _uint("nodata", nodata)
    arr = np.asarray(a)
    if arr.ndim != 3:
        raise InvalidArgumentError(f"from_array needs a 3D array, got {arr.ndim}D with shape {arr.shape}")
    if arr.size == 0:
        raise InvalidArgumentError(f"from_array needs a non-empty array, got shape {arr.shape}")
    perm = _axis_permutation(axis_order)
    source_dtype = str(arr.dtype)
    quant = None
    if quantize is not None:
        if arr.dtype.kind not in "biuf":
            raise _dtype_error(arr.dtype)
        arr, nodata, quant = _quantize(arr, quantize, nodata)
    elif arr.dtype.newbyteorder("=") not in _DTYPES:
        raise _dtype_error(arr.dtype)
    elif not arr.dtype.isnative:
        arr = arr.astype(arr.dtype.newbyteorder("="))
    if nodata is not None and nodata > np.iinfo(arr.dtype).max:
        raise InvalidArgumentError(f"nodata={nodata} does not fit the dtype {arr.dtype} (0..{np.iinfo(arr.dtype).max})")
    attr_list = None if attributes is None else _check_attributes(_as_attributes(attributes), arr.dtype)
    geo = None if georef is None else _check_georef(_as_georef(georef))
    zyx = arr.transpose(perm)
    if not zyx.flags.c_contiguous:
        zyx = np.ascontiguousarray(zyx)
    core = _core.Core.build(
        zyx,
        codec=codec,
        block_size=block_size or 0,
        max_error=max_error,
        min_thickness=min_thickness,
        attr_tolerance=attr_tolerance,
        merge=merge,
        nodata=nodata,
        mipmaps=mipmaps,
        threads=threads,
    )
    meta: dict[str, Any] = {
        "creator": f"quadstack-python {_core.VERSION}",
        "created": _creation_time(),
        "source": {"format": "numpy", "dtype": source_dtype, "axis_order": axis_order},
        "build": {
            "merge": merge,
            "codec": codec,
            "block": block_size or "auto",
            "max_error": max_error,
            "min_thickness": min_thickness,
            "attr_tolerance": attr_tolerance,
            "mipmaps": mipmaps,
        },
    }
    if quant is not None:
        meta["quantize"] = quant
    if metadata:
        meta.update(metadata)
    q = QuadStack(core)
    q.metadata = meta
    if attr_list is not None:
        q.attributes = attr_list
    if geo is not None:
        q.georef = geo
    return q


def open(  # noqa: A001
    path: str | os.PathLike[str], verify: bool = True, *, check_invariant: bool = False, mmap: bool = True
) -> QuadStack:
    """Opens a .qs file by mapping it: queries read the mapped bytes in place (no parse
    step, no copy). ``verify`` checks the section checksums (turn off only for trusted
    files: the structural checks that make queries memory-safe always run);
    ``check_invariant`` also runs the full layering validation (O(columns x layers)).

    A mapping is only as stable as the file. When another program truncates or rewrites
    the file in place (``cp new.qs f.qs``; writers that replace files by rename, as every
    QuadStack writer does, are safe) while it is open, a query touching the lost pages
    gets SIGBUS, which ends the Python process. ``mmap=False`` reads the file into memory
    once instead (the file's size in RAM; later changes to the file are not seen).

    Raises an :class:`IoError` when the file cannot be opened or mapped (also when it is
    not a regular file: a FIFO is refused, never waited on), and an
    :class:`InvalidFileError` subclass naming the field when its content is rejected."""
    p = os.fspath(path)
    if mmap:
        return _of_variables(_core.Core.open_variables(p, verify, check_invariant))
    return _of_variables(_core.Core.variables_from_bytes(_read_regular_file(p), verify, check_invariant))


def _of_variables(variables: list[tuple[str, str, float, float, _core.Core]]) -> QuadStack:
    """The QuadStack of variable 0 of a file; with several variables it knows the others
    (:attr:`QuadStack.variables`, ``qs["name"]``)."""
    q = QuadStack(variables[0][4])
    if len(variables) > 1:
        q._vars = tuple(variables)
        q._index = 0
        q._whole = True
    return q


def _read_regular_file(path: str) -> bytes:
    """The bytes of a regular file, opened without blocking (a FIFO would block the open)."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise IoError(f"cannot open '{path}': {e.strerror}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = "a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else "not a regular file"
            raise IoError(f"file '{path}' is {kind}, not a regular file")
        os.set_blocking(fd, True)
        chunks = []
        while True:
            b = os.read(fd, 1 << 26)
            if not b:
                break
            chunks.append(b)
        return b"".join(chunks)
    finally:
        os.close(fd)


def from_bytes(data: bytes, verify: bool = True, *, check_invariant: bool = False) -> QuadStack:
    """A QuadStack from the bytes of a .qs file (as :meth:`QuadStack.to_bytes` returns);
    of a file of several variables, variable 0, knowing the others."""
    return _of_variables(_core.Core.variables_from_bytes(bytes(data), verify, check_invariant))


def combine_variables(named: list[tuple[str, QuadStack]], units: dict[str, str] | None = None) -> QuadStack:
    """One QuadStack of several variables on one grid (a file of several variables when
    saved): variable 0 (``named[0]``) with the others reachable by name. Every variable
    must have the first one's shape (InvalidArgumentError naming it); names are unique and
    non-empty. The georeference and metadata saved are the first variable's. A variable
    built with ``quantize`` keeps its step and offset as the file's Scale_Factor and
    Add_Offset."""
    if not named:
        raise InvalidArgumentError("no variable to combine")
    shape = named[0][1].shape
    seen: set[str] = set()
    variables = []
    for name, q in named:
        if not name or name in seen:
            raise InvalidArgumentError(f"variable names must be unique and non-empty (got {name!r})")
        seen.add(name)
        if q.shape != shape:
            raise InvalidArgumentError(
                f"variable {name!r} has shape {q.shape}, not the shape {shape} of {named[0][0]!r}: "
                "the variables of a file share one grid"
            )
        quant = q.quantization
        scale, offset = (quant[1], quant[0]) if quant is not None else (1.0, 0.0)
        variables.append((name, (units or {}).get(name, ""), scale, offset, q._core))
    return _of_variables(variables)


# --- the QuadStack -----------------------------------------------------------------------


@dataclass(frozen=True)
class Surface:
    """A layer surface: the top or bottom of one unit over the column grid.

    Attributes:
        z: (h, w) float64 heights, row j = voxel y, column i = voxel x; NaN where the unit
            is absent. Voxel heights (integers in [0, d]) with ``coords="voxel"``, CRS Z
            at the column centres with ``coords="world"``.
        geotransform: GDAL geotransform of the grid (corner of column (i, j) at
            X = gt[0] + i*gt[1] + j*gt[2], Y = gt[3] + i*gt[4] + j*gt[5]); None without a
            georeference.
        value: the unit's voxel value; name: its name in the attribute table ("" if none).
        which: "top" or "bottom"; coords: "voxel" or "world".
        epsg, wkt: the CRS (0 / "" when none).
    """

    z: np.ndarray
    geotransform: tuple[float, float, float, float, float, float] | None
    value: int
    name: str
    which: str
    coords: str
    epsg: int
    wkt: str


class QuadStack:
    """A layered volume stored as a QuadStack (Graciano et al. 2020): a quadtree over the
    x/y plane whose nodes hold stacks of intervals with compressed heightfields.

    Make one with :func:`from_array`, :func:`open`, :func:`from_bytes` or
    :func:`from_xarray`. It behaves like a read-only 3D array of shape ``(d, h, w)``
    indexed ``qs[z, y, x]`` (see :meth:`__getitem__`), answers point, column and surface
    queries, and writes .qs files that the ``qs`` command-line tool reads. Queries are
    thread-safe and release the GIL.
    """

    __slots__ = ("_core", "_vars", "_index", "_whole", "__weakref__")

    def __init__(self, core: _core.Core) -> None:
        """Wraps a compiled QuadStack; use :func:`from_array` or :func:`open` instead."""
        if not isinstance(core, _core.Core):
            raise InvalidArgumentError("QuadStack() wraps a compiled core; use quadstack.from_array or quadstack.open")
        self._core = core
        # A file of several variables: (name, units, scale_factor, add_offset, core) of each,
        # and which one this is.
        self._vars: tuple[tuple[str, str, float, float, Any], ...] | None = None
        self._index = 0
        self._whole = False  # the file as opened (variable 0 standing for all), not qs["name"]

    # --- variables (a file of several: format 1.1, VARS) ---

    @property
    def variables(self) -> tuple[str, ...]:
        """The names of the file's variables in order, when it holds several (``qs["name"]``
        gives each one; this QuadStack is :attr:`name`); ``()`` for a single-variable
        volume."""
        return tuple(v[0] for v in self._vars) if self._vars else ()

    @property
    def name(self) -> str | None:
        """This variable's name in a file of several, else None."""
        return self._vars[self._index][0] if self._vars else None

    @property
    def units(self) -> str:
        """This variable's units in a file of several ("" when none or single-variable)."""
        return self._vars[self._index][1] if self._vars else ""

    def variable(self, name: str) -> QuadStack:
        """The variable ``name`` of a file of several (``qs[name]``); NotFoundError names the
        variables there are."""
        for i, v in enumerate(self._vars or ()):
            if v[0] == name:
                q = QuadStack(v[4])
                q._vars = self._vars
                q._index = i
                return q
        names = ", ".join(self.variables) or "none: the volume has one unnamed variable"
        raise NotFoundError(f"no variable {name!r} (variables: {names})")

    # --- description ---

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(d, h, w)``: the voxel counts along z, y and x (numpy order)."""
        w, h, d = self._core.dims
        return d, h, w

    @property
    def ndim(self) -> int:
        """Always 3."""
        return 3

    @property
    def size(self) -> int:
        """Number of voxels."""
        d, h, w = self.shape
        return d * h * w

    @property
    def dtype(self) -> np.dtype:
        """numpy dtype of the values: uint8, uint16 or uint32."""
        return np.dtype(self._core.dtype)

    @property
    def nbytes(self) -> int:
        """Bytes of the core sections (tree, gstacks, heightfields, palette): what the
        QuadStack occupies and what :attr:`bpv` measures. The optional min-max mipmaps are
        counted separately (``stats["mipmap_bytes"]``)."""
        return int(self._core.core_bytes)

    @property
    def bpv(self) -> float:
        """Bits per voxel of the core sections."""
        return 8.0 * self.nbytes / self.size

    @property
    def nodata(self) -> int | None:
        """The nodata value, or None."""
        return self._core.nodata

    @property
    def stats(self) -> dict[str, Any]:
        """Build statistics with the keys of ``qs info --json``'s "structure": structure
        counts, bytes per part, bpv, codecs, matching, lossy report, seconds per phase.
        For a QuadStack read from a file only the structural fields are filled."""
        return self._core.stats()

    @property
    def attributes(self) -> list[Attribute]:
        """The attribute table (a copy, sorted by value); assign a list of
        :class:`Attribute` / dicts or a ``{value: name}`` mapping to change it."""
        return self._core.attributes

    @attributes.setter
    def attributes(self, attrs: AttributesLike) -> None:
        self._core.attributes = _check_attributes(_as_attributes(attrs), self.dtype)

    @property
    def georef(self) -> Georeference | None:
        """The georeference (a copy), or None. Assign a :class:`Georeference`, a dict with
        ``voxel_to_crs`` (4x4) or ``origin`` + ``spacing`` (+ ``rotation``) and optionally
        ``epsg``, ``wkt``, ``vertical`` ("up"/"down"), ``vertical_datum``,
        ``linear_unit``; or None to remove it."""
        return self._core.georef

    @georef.setter
    def georef(self, g: GeorefLike) -> None:
        self._core.georef = _check_georef(_as_georef(g))

    @property
    def metadata(self) -> Any:
        """The JSON metadata section, parsed (a str when it is not JSON; None when empty).
        Assign a dict (or a JSON string) to replace it."""
        text = self._core.metadata
        if not text:
            return None
        try:
            return json.loads(text)
        except ValueError:
            return text

    @metadata.setter
    def metadata(self, m: Any) -> None:
        self._core.metadata = "" if m is None else m if isinstance(m, str) else json.dumps(m)

    @property
    def quantization(self) -> tuple[float, float] | None:
        """``(add_offset, scale_factor)`` of a QuadStack built with ``quantize``, else None:
        a value v stands for ``add_offset + v * scale_factor``."""
        m = self.metadata
        if self._vars:
            _, _, scale, offset, _ = self._vars[self._index]
            return None if (scale, offset) == (1.0, 0.0) else (offset, scale)
        q = m.get("quantize") if isinstance(m, dict) else None
        if not isinstance(q, dict):
            return None
        return float(q.get("add_offset", 0.0)), float(q.get("scale_factor", 1.0))

    def __repr__(self) -> str:
        d, h, w = self.shape
        g = self.georef
        crs = "" if g is None else f", crs=EPSG:{g.epsg}" if g.epsg else ", georeferenced"
        var = f" variable={self.name!r} of {list(self.variables)}" if self._vars else ""
        return f"<QuadStack shape=({d}, {h}, {w}) dtype={self.dtype} bpv={self.bpv:.4f}{crs}{var}>"

    def __len__(self) -> int:
        return self.shape[0]

    # --- files ---

    def _variable_tuples(self) -> list[tuple[str, str, float, float, Any]]:
        return [(n, u, s, o, self._core if i == self._index else c) for i, (n, u, s, o, c) in enumerate(self._vars or ())]

    def save(self, path: str | os.PathLike[str], storage: str = "mapped") -> None:
        """Writes a .qs file atomically (a temporary file in the same folder, fsync,
        rename): an interrupted save leaves any older file intact. A QuadStack of a file
        of several variables writes all of them, with this one's georeference and
        metadata as the file's. ``storage="mapped"`` writes the arrays as they are in
        memory (:func:`open` maps and queries them in place); ``"compact"`` writes the
        smaller file that ``qs convert`` writes by default (heightfields as prediction
        residuals, bricks as their voxels, LZMA2-compressed sections; decoded at load,
        format 1.1)."""
        if self._vars:
            _core.Core.save_variables(os.fspath(path), self._variable_tuples(), self.georef, self._core.metadata,
                                      storage)
            return
        self._core.save(os.fspath(path), storage)

    def to_bytes(self, storage: str = "mapped") -> bytes:
        """The bytes of the .qs file (deterministic; every variable, as :meth:`save`)."""
        if self._vars:
            return _core.Core.variables_to_bytes(self._variable_tuples(), self.georef, self._core.metadata, storage)
        return self._core.to_bytes(storage)

    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        return from_bytes, (self.to_bytes(),)

    def validate(self, invariant: bool = True) -> None:
        """Runs libqs's structural checks and, with ``invariant``, the layering invariant
        at every column; raises the matching :class:`InvalidFileError` on failure."""
        self._core.validate(invariant)

    # --- dense access ---

    def to_array(
        self, axis_order: str = "zyx", *, threads: int = 0, dequantize: bool = False, max_bytes: int | None = None
    ) -> np.ndarray:
        """Decodes the whole volume. The result is C-contiguous in ``axis_order="zyx"``
        (shape ``(d, h, w)``); other orders are transposed views of it. With
        ``dequantize`` a quantised QuadStack gives float64 ``add_offset + v * scale_factor``
        with NaN for nodata. Above ``max_bytes`` (default :func:`quadstack.decode_limit`)
        it raises LimitExceededError instead of allocating."""
        threads = _uint("threads", threads)
        d, h, w = self.shape
        _check_decode((d, h, w), self.dtype, max_bytes)
        out = np.empty((d, h, w), dtype=self.dtype)
        self._core.decode_box_into((0, 0, 0), (w, h, d), out, threads)
        if dequantize:
            out = self._dequantize(out)
        zyx = _axis_permutation(axis_order)
        # Inverse of the permutation axis_order -> zyx.
        return out.transpose(np.argsort(zyx)) if zyx != (0, 1, 2) else out

    def _dequantize(self, values: np.ndarray) -> np.ndarray:
        q = self.quantization
        if q is None:
            raise InvalidArgumentError("dequantize: this QuadStack was not built with quantize")
        f = q[0] + values.astype(np.float64) * q[1]
        if self.nodata is not None:
            f[values == self.nodata] = np.nan
        return f

    def __array__(self, dtype: npt.DTypeLike | None = None, copy: bool | None = None) -> np.ndarray:
        a = self.to_array()
        return a if dtype is None else a.astype(dtype, copy=False)

    def __getitem__(self, key: Any) -> np.ndarray | np.generic:
        """Box decode: ``qs[z0:z1, y0:y1, x0:x1]`` is the same array as numpy's slice of
        the dense volume. Integers (negative ones count from the end), slices with any
        step (negative too) and ``...`` are supported; only the bounding box of the
        selection is decoded. Integer arrays, booleans and ``None`` are not (use
        :meth:`sample` for point lists) and raise an IndexError."""
        if isinstance(key, str):
            return self.variable(key)  # type: ignore[return-value]
        if not isinstance(key, tuple):
            key = (key,)
        if sum(k is Ellipsis for k in key) > 1:
            raise IndexError("an index can only have a single ellipsis ('...')")
        if any(k is Ellipsis for k in key):
            i = next(n for n, k in enumerate(key) if k is Ellipsis)
            key = key[:i] + (slice(None),) * (3 - (len(key) - 1)) + key[i + 1 :]
        if len(key) > 3:
            raise IndexError(f"too many indices for a 3D QuadStack: {len(key)} were given")
        key = key + (slice(None),) * (3 - len(key))
        ranges: list[range] = []
        drop: list[bool] = []
        for axis, (k, n) in enumerate(zip(key, self.shape)):
            if isinstance(k, slice):
                ranges.append(range(*k.indices(n)))
                drop.append(False)
            elif isinstance(k, (int, np.integer)) and not isinstance(k, (bool, np.bool_)):
                i = int(k)
                if not -n <= i < n:
                    raise OutOfRangeError(f"index {i} is out of bounds for axis {axis} ({'zyx'[axis]}) with size {n}")
                i %= n
                ranges.append(range(i, i + 1))
                drop.append(True)
            else:
                raise IndexError(
                    "QuadStack indices are integers, slices and '...'; "
                    f"got {type(k).__name__} for axis {axis} (use qs.sample(points) for point lists)"
                )
        shape = tuple(len(r) for r in ranges)
        if 0 in shape:
            out = np.empty(shape, dtype=self.dtype)
        else:
            # The ends of each range in O(1): min()/max() would walk every index.
            lo = [min(r[0], r[-1]) for r in ranges]
            hi = [max(r[0], r[-1]) + 1 for r in ranges]
            _check_decode(tuple(h - l for l, h in zip(lo, hi)), self.dtype, None)
            box = np.empty(tuple(h - l for l, h in zip(lo, hi)), dtype=self.dtype)
            self._core.decode_box_into((lo[2], lo[1], lo[0]), (hi[2], hi[1], hi[0]), box, 0)
            # Within the box a positive step starts at 0, a negative one at the box's end.
            view = tuple(
                slice(None, None, r.step) if r.step > 0 else slice(h - l - 1, None, r.step)
                for r, l, h in zip(ranges, lo, hi)
            )
            out = box[view]
            if out.size * 2 < box.size:  # do not keep a much larger decoded box alive
                out = out.copy()
        return out[tuple(0 if d else slice(None) for d in drop)]

    # --- point and column queries ---

    def sample(
        self,
        points: npt.ArrayLike,
        coords: Coords = "voxel",
        *,
        outside: int | None = None,
        threads: int = 0,
    ) -> np.ndarray:
        """Values at points.

        Args:
            points: an array of shape (..., 3) holding (x, y, z) per point in the frame
                ``coords`` (integer voxel indices, or continuous coordinates).
            coords: "voxel" (the default), "world" (the georeference's CRS) or "lonlat"
                (WGS84 degrees and the CRS's vertical). A voxel point outside the volume
                of a georeferenced file raises an error naming ``coords="world"``.
            outside: value for points outside the volume; None raises an
                :class:`OutOfRangeError` naming the first such point.
            threads: worker threads, 0 for all cores.

        Returns an array of shape ``points.shape[:-1]`` and the QuadStack's dtype. The
        loop runs in C++ with the GIL released.
        """
        threads = _uint("threads", threads)
        pts = np.asarray(points)
        if pts.ndim == 0 or pts.shape[-1] != 3:
            raise InvalidArgumentError(f"points must have shape (..., 3) with (x, y, z) per point (got shape {pts.shape})")
        lead = pts.shape[:-1]
        flat = pts.reshape(-1, 3)
        out = np.empty(flat.shape[0], dtype=self.dtype)
        fill = self._fill_value(outside)
        if coords == "voxel":
            if flat.dtype.kind in "iu":
                idx = np.ascontiguousarray(flat, dtype=np.int64)
            elif flat.dtype.kind == "f":
                f = np.floor(flat)
                with np.errstate(invalid="ignore"):
                    bad = ~(np.abs(f) < 2.0**40)  # NaN, infinities and far-outside points
                if bad.any():
                    f = np.where(bad, -1.0, f)
                idx = np.ascontiguousarray(f, dtype=np.int64)
            else:
                raise DtypeError(f"voxel points must be integers or floats (got {flat.dtype})")
            try:
                self._core.sample_voxel(idx, out, fill, threads)
            except OutOfRangeError as e:
                hint = self._world_hint()
                if not hint:
                    raise
                raise OutOfRangeError(f"{e}{hint}") from None
        elif coords in ("world", "lonlat"):
            if flat.dtype.kind not in "iuf":
                raise DtypeError(f"{coords} points must be numbers (got {flat.dtype})")
            p = np.ascontiguousarray(flat, dtype=np.float64)
            (self._core.sample_world if coords == "world" else self._core.sample_lonlat)(p, out, fill, threads)
        else:
            raise InvalidArgumentError(f"coords must be 'voxel', 'world' or 'lonlat' (got {coords!r})")
        return out.reshape(lead)

    def _world_hint(self) -> str:
        """For a voxel-frame miss on a georeferenced file: how to pass CRS coordinates."""
        g = self.georef
        if g is None:
            return ""
        d, h, w = self.shape
        corners = g.voxel_to_world(np.array([[i, j, 0.0] for i in (0, w) for j in (0, h)], dtype=np.float64))
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        return (
            f" (voxel indices: coords='voxel' is the default; the file is georeferenced, pass coords='world' for CRS "
            f"coordinates: x {lo[0]:g} .. {hi[0]:g}, y {lo[1]:g} .. {hi[1]:g})"
        )

    def _fill_value(self, outside: int | None) -> int | None:
        if outside is None:
            return None
        if isinstance(outside, (bool, np.bool_)) or not isinstance(outside, (int, np.integer)):
            raise InvalidArgumentError(f"outside must be an integer value of {self.dtype} (got {outside!r})")
        v = int(outside)
        if not 0 <= v <= np.iinfo(self.dtype).max:
            raise InvalidArgumentError(f"outside={outside} does not fit {self.dtype}")
        return v

    def borehole(
        self, x: float, y: float, coords: Coords = "voxel", *, frame: bool | None = None
    ) -> np.ndarray | pandas.DataFrame:
        """The column under (x, y), top-down (a virtual borehole).

        ``coords="voxel"`` (the default, as for :meth:`sample`): column indices (floats are
        floored), heights in voxels (z up); on a georeferenced file a point outside the
        columns raises an OutOfRangeError that names ``coords="world"`` and the extent.
        ``"world"``: CRS X/Y, heights in the CRS's vertical (elevation, or depth when the
        georeference's vertical is "down"). ``"lonlat"``: WGS84 degrees, CRS heights.

        Returns one record per run with fields ``unit`` (the voxel value), ``top``,
        ``bottom``, ``thickness`` and ``name`` (from the attribute table, "nodata" for the
        nodata value, "" if none): a
        pandas DataFrame when ``frame`` is True, or when it is None and pandas is
        installed; a numpy structured array otherwise. The DataFrame's ``attrs["column"]``
        holds the voxel column (i, j).
        """
        if coords == "voxel":
            d, h, w = self.shape
            fx, fy = np.floor(float(x)), np.floor(float(y))
            if not (0 <= fx < w and 0 <= fy < h):
                raise OutOfRangeError(f"column ({x}, {y}) is outside the volume ({w}x{h} columns){self._world_hint()}")
            i, j = int(fx), int(fy)
            up_values, up_bottoms, up_tops = self._core.column(i, j)  # bottom-up voxel heights
            values = up_values[::-1]
            bottoms, tops = up_bottoms[::-1].astype(np.float64), up_tops[::-1].astype(np.float64)
            thick = tops - bottoms
        elif coords in ("world", "lonlat"):
            if coords == "lonlat":
                crs = self.lonlat_to_world(np.array([[x, y, 0.0]]))[0]
                x, y = crs[0], crs[1]
            values, tops, bottoms, thick, (i, j) = self._core.borehole(float(x), float(y))
        else:
            raise InvalidArgumentError(f"coords must be 'voxel', 'world' or 'lonlat' (got {coords!r})")
        names = {a.value: a.name for a in self.attributes}
        if self.nodata is not None and not names.get(self.nodata):
            names[self.nodata] = "nodata"  # runs of the nodata value (e.g. above the land surface)
        name_list = [names.get(int(v), "") for v in values]
        width = max([1] + [len(n) for n in name_list])
        rec = np.empty(
            len(values),
            dtype=[("unit", np.uint32), ("top", np.float64), ("bottom", np.float64), ("thickness", np.float64), ("name", f"U{width}")],
        )
        rec["unit"], rec["top"], rec["bottom"], rec["thickness"], rec["name"] = values, tops, bottoms, thick, name_list
        if frame is False:
            return rec
        try:
            import pandas as pd
        except ImportError:
            if frame:
                raise
            return rec
        df = pd.DataFrame({k: rec[k] for k in ("unit", "top", "bottom", "thickness")})
        df["name"] = name_list
        df.attrs["column"] = (int(i), int(j))
        return df

    def lonlat_to_world(self, points: npt.ArrayLike) -> np.ndarray:
        """(..., 3) WGS84 (lon, lat, height) to CRS (X, Y, Z) through the georeference's CRS
        (GeographicLib or PROJ, see qs/geo.h); heights pass through for projected CRSs."""
        return self._convert(points, self._core.lonlat_to_crs)

    def world_to_lonlat(self, points: npt.ArrayLike) -> np.ndarray:
        """(..., 3) CRS (X, Y, Z) to WGS84 (lon, lat, height)."""
        return self._convert(points, self._core.crs_to_lonlat)

    @staticmethod
    def _convert(points: npt.ArrayLike, fn: Any) -> np.ndarray:
        p = np.asarray(points, dtype=np.float64)
        if p.ndim == 0 or p.shape[-1] != 3:
            raise InvalidArgumentError(f"points must have shape (..., 3) (got shape {p.shape})")
        flat = np.ascontiguousarray(p.reshape(-1, 3))
        out = np.empty_like(flat)
        fn(flat, out)
        return out.reshape(p.shape)

    def unit_value(self, unit: int | str) -> int:
        """The voxel value of a unit given as a value or as a name in the attribute table
        (exact, else case-insensitive); NotFoundError lists the known names."""
        return self._unit(unit, "unit")

    def _unit(self, unit: int | str, name: str) -> int:
        """unit_value for the argument ``name``: a value outside 0..2^32-1 is an
        InvalidArgumentError naming it."""
        if isinstance(unit, (int, np.integer)) and not isinstance(unit, bool):
            return _uint(name, unit)
        text = str(unit)
        attrs = self.attributes
        for a in attrs:
            if a.name == text:
                return a.value
        for a in attrs:
            if a.name.lower() == text.lower():
                return a.value
        known = ", ".join(f"{a.name} ({a.value})" for a in attrs if a.name) or "the table has no names"
        raise NotFoundError(f"no unit named {text!r} in the attribute table: {known}")

    def surface(
        self,
        attr: int | str,
        which: Literal["top", "bottom"] = "top",
        *,
        occurrence: Literal["envelope", "upper", "lower"] = "envelope",
        coords: Literal["voxel", "world"] = "voxel",
    ) -> Surface:
        """The top (or bottom) surface of unit ``attr`` (a value or a unit name), read from
        the tree and heightfields without a dense decode.

        ``occurrence`` picks the runs of a unit that occurs several times in a column:
        "envelope" (top of the uppermost run, bottom of the lowermost), "upper" or
        "lower". ``coords="world"`` gives CRS Z at the column centres. Returns a
        :class:`Surface` with the (h, w) grid and the geotransform."""
        if coords not in ("voxel", "world"):
            raise InvalidArgumentError(f"coords must be 'voxel' or 'world' (got {coords!r})")
        value = self._unit(attr, "attr")
        z = self._core.surface(value, which, occurrence, coords == "world")
        g = self.georef
        gt = None
        if g is not None:
            try:
                gt = g.geotransform()
            except UnsupportedError:
                gt = None
        names = {a.value: a.name for a in self.attributes}
        return Surface(
            z=z,
            geotransform=gt,
            value=value,
            name=names.get(value, ""),
            which=which,
            coords=coords,
            epsg=g.epsg if g is not None else 0,
            wkt=g.wkt if g is not None else "",
        )

    def render(
        self,
        size: tuple[int, int] = (1280, 720),
        *,
        view: int | None = None,
        camera: tuple[float, float, float] | None = None,
        fov: float = 40.0,
        mode: Literal["surface", "composite"] = "surface",
        hide: Sequence[int | str] = (),
        opacity: Mapping[int | str, float] | None = None,
        colors: Mapping[int | str, tuple[float, float, float]] | None = None,
        visible: Mapping[int | str, bool] | None = None,
        clip: tuple[Sequence[int], Sequence[int]] | None = None,
        background: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        depth: bool = False,
        threads: int = 0,
        exaggeration: float | Literal["auto"] = "auto",
        ortho: bool = False,
    ) -> npt.NDArray[np.float32] | tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        """Ray casts one frame directly from the compressed sections on the CPU (the
        image ``qs render`` writes; no voxel decode), with the GIL released.

        ``size`` is ``(width, height)`` in pixels. The camera is one of the five standard
        views (``view=0..4``, default 0) or an orbit ``camera=(azimuth, elevation,
        distance)`` around the volume's centre (degrees from +x towards +y, degrees above
        the xy plane, multiples of the distance at which the volume just fits ``fov``, the
        vertical field of view in degrees). ``mode`` is "surface" (first shown voxel,
        shaded by its face) or "composite" (front-to-back emission-absorption). The
        transfer function is the attribute table's (colour, and opacity per voxel of path
        length from its alpha) with overrides by value or unit name: ``colors`` (RGB in
        0..1), ``visible``, ``hide`` and ``opacity`` (0..1). ``clip=(lo, hi)`` keeps the
        voxels ``lo <= (x, y, z) < hi``. ``background`` is straight RGBA in 0..1.

        As ``qs render``, the model is shown with its real proportions (the georeference's
        voxel spacing) times ``exaggeration`` vertically: "auto" (the default) takes the
        largest 1, 2 or 5 × 10^k that keeps the height at most half the larger horizontal
        extent, and 1 (voxel proportions) without a georeference. ``ortho=True`` casts
        parallel rays (an orthographic view framing the plane through the camera's target
        as the perspective camera would).

        Returns the (height, width, 4) float32 premultiplied RGBA image, row 0 at the top;
        with ``depth=True`` also the (height, width) float32 distance from the eye in voxel
        units (inf where the ray shows nothing)."""
        threads = _uint("threads", threads)
        if view is not None:
            view = _uint("view", view)
        if len(size) != 2:
            raise InvalidArgumentError(f"size must be (width, height) (got {size!r})")
        width, height = (int(v) for v in size)
        if isinstance(exaggeration, str) and exaggeration != "auto":
            raise InvalidArgumentError(f'exaggeration must be "auto" or a positive number (got {exaggeration!r})')
        exag = None if isinstance(exaggeration, str) else float(exaggeration)  # checked by the core
        if width < 1 or height < 1:
            raise InvalidArgumentError(f"size must be positive (got {size!r})")
        box = None
        if clip is not None:
            lo, hi = clip
            if len(lo) != 3 or len(hi) != 3:
                raise InvalidArgumentError("clip must be ((x0, y0, z0), (x1, y1, z1))")
            if min(*lo, *hi) < 0:
                raise InvalidArgumentError(f"clip bounds must be non-negative (got {clip!r})")
            box = tuple(int(v) for v in (*lo, *hi))
        rgba, z = self._core.render(
            width,
            height,
            view=view,
            camera=None if camera is None else tuple(float(v) for v in camera),
            fov=float(fov),
            mode=mode,
            hide=[self._unit(v, "hide") for v in hide],
            opacity={self._unit(k, "opacity"): float(v) for k, v in (opacity or {}).items()},
            colors={self._unit(k, "colors"): tuple(float(c) for c in v) for k, v in (colors or {}).items()},
            visible={self._unit(k, "visible"): bool(v) for k, v in (visible or {}).items()},
            clip=box,
            background=tuple(float(v) for v in background),
            threads=threads,
            exaggeration=exag,
            ortho=bool(ortho),
        )
        return (rgba, z) if depth else rgba

    to_pyvista = _to_pyvista

    def to_xarray(
        self, *, threads: int = 0, chunks: Any = None, mask_nodata: bool = True
    ) -> xarray.DataArray | xarray.Dataset:
        """The volume as an xarray.DataArray with dims ("z", "y", "x"), voxel-centre
        coordinates in CRS units when the georeference is axis-aligned, and the CRS as
        rioxarray/CF expect it (a ``spatial_ref`` coordinate holding the CF grid mapping:
        ``grid_mapping_name`` and its parameters, ``crs_wkt`` and ``spatial_ref`` (the
        WKT, through PROJ also for an EPSG-only georeference), ``GeoTransform``; the data
        variable's ``grid_mapping``), so ``da.rio.crs`` is set; units as CF
        ``flag_values`` / ``flag_meanings``. The array is named after the variable the
        volume came from (a NetCDF import's or from_xarray's DataArray), else
        "quadstack". Needs xarray.

        ``mask_nodata`` (default): nodata as NaN (float values) and quantized values
        scaled, as ``xr.open_dataset`` decodes CF data, with ``_FillValue``, ``dtype``
        (and the quantization) in ``.encoding`` so that ``to_netcdf`` writes the stored
        integers back. ``mask_nodata=False``: the stored integers, with ``_FillValue`` (and
        ``scale_factor`` / ``add_offset``) as attributes. With ``chunks`` (a dask chunk
        spec: ``{}`` or ``"auto"`` for 256 x 256 columns by the full depth, an int, a
        tuple, or a dict by dim name) the data are a dask array whose chunks are box
        decodes, run when computed: nothing is decoded here. Needs dask.

        A file of several variables (:attr:`variables`) as :func:`open` returns it gives
        an xarray.Dataset instead: one such DataArray per variable, named by the
        variables, on the shared coordinates; ``qs["name"].to_xarray()`` is that
        variable's DataArray."""
        from ._xarray import to_xarray

        if self._vars and self._whole:
            import xarray as xr

            return xr.Dataset(
                {
                    name: to_xarray(self.variable(name), threads=_uint("threads", threads), chunks=chunks, mask_nodata=mask_nodata)
                    for name in self.variables
                }
            )
        return to_xarray(self, threads=_uint("threads", threads), chunks=chunks, mask_nodata=mask_nodata)
