"""quadstack: compact, directly queryable layered volumes (QuadStack, Graciano et al.
2020) for numpy, xarray and GIS pipelines.

    import numpy as np, quadstack
    qs = quadstack.from_array(a)              # a: (z, y, x) uint8/uint16/uint32 array
    qs.save("model.qs")                       # atomic write; `qs info model.qs` reads it
    qs = quadstack.open("model.qs")           # memory-mapped, no parse step
    qs[10:20, :, ::2]                         # box decode, same as numpy slicing
    qs.sample(points, coords="world")         # (N, 3) points -> (N,) values
    qs.borehole(x, y, coords="world")         # runs of one column, top-down
    qs.surface("Sand", "top").z               # (h, w) layer surface

Errors from the library are :class:`QuadStackError` subclasses, one per error code.
"""

from ._core import FORMAT_VERSION, VERSION, Attribute, Georeference
from ._errors import (
    BadMagicError,
    ChecksumMismatchError,
    CorruptFileError,
    DimsOverflowError,
    DtypeError,
    InvalidArgumentError,
    InvalidFileError,
    InvariantViolationError,
    IoError,
    LimitExceededError,
    NotFoundError,
    OutOfMemoryError,
    OutOfRangeError,
    ParseError,
    QuadStackError,
    TreeCycleError,
    TruncatedError,
    UnknownCodecError,
    UnknownRequiredSectionError,
    UnsupportedError,
    UnsupportedVersionError,
)
from ._api import QuadStack, Surface, decode_limit, from_array, from_bytes, open, set_decode_limit  # noqa: A004
from ._xarray import from_xarray

__version__: str = VERSION

__all__ = [
    "decode_limit",
    "set_decode_limit",
    "FORMAT_VERSION",
    "Attribute",
    "BadMagicError",
    "ChecksumMismatchError",
    "CorruptFileError",
    "DimsOverflowError",
    "DtypeError",
    "Georeference",
    "InvalidArgumentError",
    "InvalidFileError",
    "InvariantViolationError",
    "IoError",
    "LimitExceededError",
    "NotFoundError",
    "OutOfMemoryError",
    "OutOfRangeError",
    "ParseError",
    "QuadStack",
    "QuadStackError",
    "Surface",
    "TreeCycleError",
    "TruncatedError",
    "UnknownCodecError",
    "UnknownRequiredSectionError",
    "UnsupportedError",
    "UnsupportedVersionError",
    "__version__",
    "from_array",
    "from_bytes",
    "from_xarray",
    "open",
]
