"""
Compiled core of the quadstack package (nanobind over libqs). Use the `quadstack` package instead.
"""

from collections.abc import Mapping, Sequence
from typing import Annotated

import numpy
from numpy.typing import NDArray


VERSION: str = '1.0.0'

FORMAT_VERSION: str = '1.0'

def error_code_name(code: int) -> str:
    """
    Short stable name of a libqs error code, e.g. 'checksum-mismatch' for 6.
    """

DECODE_LIMIT_BYTES: int = 2147483648

def tile_grid(w: int, h: int, d: int, tile: int) -> list[list[int]]:
    """
    The tiles of a tiled build: (x0, y0, w, h) per tile, in the order of the file.
    """

def assemble_tiles(w: int, h: int, d: int, dtype: str, nodata: int | None, tile: int, tiles: Sequence[bytes], mipmaps: bool = True, threads: int = 0) -> Core:
    """
    Assembles the tiles' .qs bytes (one per tile of tile_grid) into one QuadStack.
    """

class Attribute:
    """
    What one voxel value means: a display name (e.g. a stratigraphic unit), an sRGB colour with opacity (0..255 each) and free key/value properties.
    """

    def __init__(self, value: int, name: str = '', rgba: Sequence[int] | None = None, properties: dict | None = None) -> None:
        """
        An entry for voxel value `value`; rgba defaults to the library's distinct colour for the value.
        """

    @property
    def value(self) -> int:
        """The voxel value this entry describes."""

    @value.setter
    def value(self, arg: int, /) -> None: ...

    @property
    def name(self) -> str:
        """UTF-8 display name."""

    @name.setter
    def name(self, arg: str, /) -> None: ...

    @property
    def rgba(self) -> list[int]:
        """sRGB colour and opacity, 0..255 each."""

    @rgba.setter
    def rgba(self, arg: Sequence[int], /) -> None: ...

    @property
    def properties(self) -> dict:
        """Free key/value properties (str -> str)."""

    @properties.setter
    def properties(self, arg: dict, /) -> None: ...

    def __eq__(self, other: object) -> bool: ...

    def __repr__(self) -> str: ...

class Georeference:
    """
    How voxel indices map to a coordinate reference system: the corner of voxel (i, j, k) is at voxel_to_crs @ (i, j, k, 1) in the CRS (EPSG code and/or WKT, kept verbatim).
    """

    def __init__(self, voxel_to_crs: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='C', device='cpu', writable=False)] | None = None, epsg: int = 0, wkt: str = '', vertical: str = 'up', vertical_datum: str = '', linear_unit: str = 'metre') -> None:
        """
        A georeference from a 4x4 row-major affine matrix (identity when None), an EPSG code (0: none), a WKT string, the vertical axis ('up': CRS Z is elevation, 'down': depth), the vertical datum and unit.
        """

    @staticmethod
    def from_origin_spacing(origin: Sequence[float], spacing: Sequence[float], rotation: float = 0.0, vertical: str = 'up', epsg: int = 0, wkt: str = '', vertical_datum: str = '') -> Georeference:
        """
        A georeference from the CRS position of the corner of voxel (0, 0, 0), the voxel spacing (CRS units per voxel along i, j, k; positive) and a rotation of the i/j axes about the vertical (degrees, counter-clockwise from CRS X). With vertical='down', CRS Z is a depth: Z = origin[2] - k * spacing[2].
        """

    @property
    def voxel_to_crs(self) -> NDArray[numpy.float64]:
        """
        The 4x4 row-major voxel -> CRS affine matrix (a copy; assign a new one to change it).
        """

    @voxel_to_crs.setter
    def voxel_to_crs(self, arg: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='C', device='cpu', writable=False)], /) -> None: ...

    @property
    def epsg(self) -> int:
        """EPSG code of the (horizontal or compound) CRS; 0: none."""

    @epsg.setter
    def epsg(self, arg: int, /) -> None: ...

    @property
    def wkt(self) -> str:
        """WKT of the CRS, verbatim; may be empty."""

    @wkt.setter
    def wkt(self, arg: str, /) -> None: ...

    @property
    def vertical(self) -> str:
        """
        'up' when CRS Z is an elevation (grows with k), 'down' when it is a depth.
        """

    @vertical.setter
    def vertical(self, arg: str, /) -> None: ...

    @property
    def vertical_datum(self) -> str:
        """Vertical datum, e.g. 'NAP'; may be empty."""

    @vertical_datum.setter
    def vertical_datum(self, arg: str, /) -> None: ...

    @property
    def linear_unit(self) -> str:
        """Linear unit of the CRS, e.g. 'metre'."""

    @linear_unit.setter
    def linear_unit(self, arg: str, /) -> None: ...

    def voxel_to_world(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]) -> NDArray[numpy.float64]:
        """(N, 3) continuous voxel points (x, y, z) to CRS points (X, Y, Z)."""

    def world_to_voxel(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]) -> NDArray[numpy.float64]:
        """(N, 3) CRS points (X, Y, Z) to continuous voxel points (x, y, z)."""

    def geotransform(self) -> tuple[float, float, float, float, float, float]:
        """
        GDAL geotransform of the column grid: the corner (i, j) is at X = gt[0] + i*gt[1] + j*gt[2], Y = gt[3] + i*gt[4] + j*gt[5] (row j = voxel y). UnsupportedError when X/Y depend on k.
        """

    def grid_mapping(self) -> dict:
        """
        The CRS as the attributes of a CF grid mapping variable, through PROJ: grid_mapping_name and its parameters where CF names the projection, crs_wkt and spatial_ref (the georeference's WKT, else PROJ's WKT1 of its EPSG code), epsg_code. {} when no CRS is declared; UnsupportedError for an EPSG code PROJ does not know.
        """

    def __eq__(self, other: object) -> bool: ...

    def __repr__(self) -> str: ...

    def __getstate__(self) -> tuple[list[float], int, str, str, str, str]: ...

    def __setstate__(self, arg: tuple[Sequence[float], int, str, str, str, str], /) -> None: ...

class Core:
    """
    A QuadStack held by the compiled module (wrapped by quadstack.QuadStack).
    """

    @staticmethod
    def build(array: Annotated[NDArray, dict(shape=(None, None, None), order='C', device='cpu', writable=False)], codec: str = 'auto', block_size: int = 0, max_error: int = 0, min_thickness: int = 0, attr_tolerance: int = 0, merge: bool = True, absorb_pinch_outs: bool = True, nodata: int | None = None, mipmaps: bool = True, mip_first_level: int = 4, threads: int = 0, bricks: bool = True) -> Core:
        """
        Builds from a C-contiguous (z, y, x) uint8/uint16/uint32 array, used in place (no copy); the GIL is released during the build.
        """

    @staticmethod
    def open(path: str, verify: bool = True, check_invariant: bool = False) -> Core:
        """
        Maps a .qs file (queries read the mapping in place; a compact file is decoded at load).
        """

    @staticmethod
    def from_bytes(data: bytes, verify: bool = True, check_invariant: bool = False) -> Core:
        """Reads the bytes of a .qs file (copied)."""

    @staticmethod
    def open_variables(path: str, verify: bool = True, check_invariant: bool = False) -> list[tuple[str, str, float, float, Core]]:
        """
        Maps a .qs file and reads every variable: a list of (name, units, scale_factor, add_offset, Core); a file of one variable gives one entry named ''.
        """

    @staticmethod
    def variables_from_bytes(data: bytes, verify: bool = True, check_invariant: bool = False) -> list[tuple[str, str, float, float, Core]]:
        """open_variables of the bytes of a .qs file (copied)."""

    @staticmethod
    def save_variables(path: str, variables: Sequence[tuple[str, str, float, float, Core]], georef: Georeference | None, metadata: str, storage: str = 'mapped') -> None:
        """
        Writes variables on one grid as one .qs file (format 1.1, VARS; one variable: the single-variable file), atomically.
        """

    @staticmethod
    def variables_to_bytes(variables: Sequence[tuple[str, str, float, float, Core]], georef: Georeference | None, metadata: str, storage: str = 'mapped') -> bytes:
        """The bytes save_variables writes."""

    def save(self, path: str, storage: str = 'mapped') -> None:
        """
        Writes a .qs file atomically (temporary file, fsync, rename); storage 'mapped' (queried in place from a mapping) or 'compact' (codec 6 and LZMA2 sections, decoded at load).
        """

    def to_bytes(self, storage: str = 'mapped') -> bytes:
        """The bytes of the .qs file."""

    @property
    def dims(self) -> list[int]:
        """(w, h, d) in voxels."""

    @property
    def dtype(self) -> str:
        """numpy dtype name."""

    @property
    def nodata(self) -> int | None:
        """The nodata value, or None."""

    @property
    def core_bytes(self) -> int:
        """Bytes of the core sections (tree, gstacks, heightfields, palette)."""

    @property
    def mipmap_bytes(self) -> int:
        """Bytes of the optional min-max mipmaps."""

    def stats(self) -> dict:
        """Build statistics (structure only for a QuadStack read from a file)."""

    @property
    def metadata(self) -> str:
        """The JSON metadata section (a string)."""

    @metadata.setter
    def metadata(self, arg: str, /) -> None: ...

    @property
    def attributes(self) -> list[Attribute]:
        """The attribute table, sorted by value."""

    @attributes.setter
    def attributes(self, arg: Sequence[Attribute], /) -> None: ...

    @property
    def georef(self) -> Georeference | None:
        """The georeference, or None."""

    @georef.setter
    def georef(self, arg: Georeference | None, /) -> None: ...

    def validate(self, invariant: bool = True) -> None:
        """
        Structural checks, and with invariant=True the layering invariant at every column.
        """

    def sample_voxel(self, points: Annotated[NDArray[numpy.int64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], out: Annotated[NDArray, dict(shape=(None,), order='C', device='cpu')], outside: int | None = None, threads: int = 0) -> None: ...

    def sample_world(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], out: Annotated[NDArray, dict(shape=(None,), order='C', device='cpu')], outside: int | None = None, threads: int = 0) -> None: ...

    def sample_lonlat(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], out: Annotated[NDArray, dict(shape=(None,), order='C', device='cpu')], outside: int | None = None, threads: int = 0) -> None: ...

    def lonlat_to_crs(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')]) -> None: ...

    def crs_to_lonlat(self, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')]) -> None: ...

    def decode_box_into(self, lo: Sequence[int], hi: Sequence[int], out: Annotated[NDArray, dict(shape=(None, None, None), order='C', device='cpu')], threads: int = 0) -> None:
        """
        Decodes voxels [lo, hi) ((x, y, z) each) into a C-contiguous (z, y, x) array.
        """

    def column(self, x: int, y: int) -> tuple[NDArray[numpy.uint32], NDArray[numpy.uint32], NDArray[numpy.uint32]]:
        """Runs of column (x, y) bottom-up: (values, bottoms, tops)."""

    def borehole(self, x: float, y: float) -> tuple[NDArray[numpy.uint32], NDArray[numpy.float64], NDArray[numpy.float64], NDArray[numpy.float64], list[int]]:
        """
        The column under CRS point (x, y), top-down: (values, tops, bottoms, thicknesses, (i, j)).
        """

    def render(self, width: int, height: int, view: int | None = None, camera: Sequence[float] | None = None, fov: float = 40.0, mode: str = 'surface', hide: Sequence[int] = [], opacity: Mapping[int, float] = {}, colors: Mapping[int, Sequence[float]] = {}, visible: Mapping[int, bool] = {}, clip: Sequence[int] | None = None, background: Sequence[float] = [0.0, 0.0, 0.0, 0.0], threads: int = 0, exaggeration: float | None = None, ortho: bool = False) -> tuple[NDArray[numpy.float32], NDArray[numpy.float32]]:
        """
        Ray casts a frame on the CPU from the sections (qs/render.h): ((h, w, 4) float32 premultiplied RGBA, (h, w) float32 depth in voxel units, inf where nothing is shown); the GIL is released. exaggeration: the vertical exaggeration of the model shown with its georeference's spacing (None: auto, 1 without a georeference); ortho: an orthographic camera.
        """

    def surface(self, value: int, which: str = 'top', occurrence: str = 'envelope', world: bool = False) -> NDArray[numpy.float64]:
        """(h, w) float64 grid of the top or bottom of a unit; NaN where absent."""
