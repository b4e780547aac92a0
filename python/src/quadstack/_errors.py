"""Exceptions of the quadstack package: one class per libqs ErrorCode.

Every error that libqs reports (a ``qs::Status``) is raised as the subclass of
:class:`QuadStackError` for its numbered code, with the library's message as ``str(e)``,
the number as ``e.code`` and the stable short name as ``e.code_name``. Each class also
derives from the builtin exception a Python caller would expect (``OSError`` for I/O,
``IndexError`` for coordinates outside the volume, ``ValueError`` for bad arguments and
damaged files, ...), so generic handlers keep working. The numbers are libqs's
(``qs/status.h``) and never change.
"""

from __future__ import annotations

__all__ = [
    "QuadStackError",
    "InvalidArgumentError",
    "DtypeError",
    "IoError",
    "InvalidFileError",
    "BadMagicError",
    "UnsupportedVersionError",
    "TruncatedError",
    "ChecksumMismatchError",
    "CorruptFileError",
    "LimitExceededError",
    "UnknownRequiredSectionError",
    "InvariantViolationError",
    "TreeCycleError",
    "UnknownCodecError",
    "OutOfRangeError",
    "UnsupportedError",
    "ParseError",
    "DimsOverflowError",
    "OutOfMemoryError",
    "NotFoundError",
    "from_code",
]


_BY_CODE: dict[int, type[QuadStackError]] = {}


class QuadStackError(Exception):
    """Base class of every error raised by quadstack.

    Attributes:
        code: the libqs ErrorCode number (see ``qs/status.h``).
        code_name: its stable short name, e.g. ``"checksum-mismatch"``.

    A subclass that stands for a code names it in its bases,
    ``class CorruptFileError(InvalidFileError, code=7, code_name="corrupt")``: that sets
    both attributes and makes it the class that :func:`from_code` raises for the code.
    """

    code: int = 0
    code_name: str = "unknown"

    def __init_subclass__(cls, code: int | None = None, code_name: str | None = None, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if code is None:
            return
        if code_name is None or code in _BY_CODE:
            raise TypeError(f"{cls.__name__}: error code {code} needs a code_name and a class of its own")
        cls.code, cls.code_name = code, code_name
        _BY_CODE[code] = cls

    def __init__(self, message: str, code: int | None = None) -> None:
        super().__init__(message)
        if code is not None and code != type(self).code:
            self.code = code
            self.code_name = f"unknown-{code}"

    @property
    def message(self) -> str:
        """The library's message (the same as ``str(self)``)."""
        return str(self.args[0]) if self.args else ""


class InvalidArgumentError(QuadStackError, ValueError, code=1, code_name="invalid-argument"):
    """A caller-supplied value is out of its domain (code 1)."""


class DtypeError(InvalidArgumentError, TypeError):
    """An array of a dtype quadstack cannot take (code 1, also a ``TypeError``)."""


class IoError(QuadStackError, OSError, code=2, code_name="io-error"):
    """Opening, reading, writing, renaming or mapping a file failed (code 2)."""


class InvalidFileError(QuadStackError, ValueError):
    """Base class of the errors that reject a file's content (codes 3 to 12)."""


class BadMagicError(InvalidFileError, code=3, code_name="bad-magic"):
    """Not a QuadStack file (code 3)."""


class UnsupportedVersionError(InvalidFileError, code=4, code_name="unsupported-version"):
    """A format major version newer than this reader (code 4)."""


class TruncatedError(InvalidFileError, code=5, code_name="truncated"):
    """A file or section shorter than its declared size (code 5)."""


class ChecksumMismatchError(InvalidFileError, code=6, code_name="checksum-mismatch"):
    """A section's checksum does not match its bytes (code 6)."""


class CorruptFileError(InvalidFileError, code=7, code_name="corrupt"):
    """A structural field is out of range or inconsistent (code 7)."""


class LimitExceededError(InvalidFileError, code=8, code_name="limit-exceeded"):
    """A reader limit (dims, nodes, bytes) was exceeded (code 8)."""


class UnknownRequiredSectionError(InvalidFileError, code=9, code_name="unknown-required-section"):
    """A required section this reader does not know (code 9)."""


class InvariantViolationError(InvalidFileError, code=10, code_name="invariant-violation"):
    """Interval tops not ordered or not ending at the volume's depth (code 10)."""


class TreeCycleError(InvalidFileError, code=11, code_name="tree-cycle"):
    """A tree child link that does not point forward (code 11)."""


class UnknownCodecError(InvalidFileError, code=12, code_name="unknown-codec"):
    """A heightfield codec id this reader does not know (code 12)."""


class OutOfRangeError(QuadStackError, IndexError, code=13, code_name="out-of-range"):
    """Query coordinates outside the volume (code 13)."""


class UnsupportedError(QuadStackError, NotImplementedError, code=14, code_name="unsupported"):
    """A valid request this build cannot serve (code 14)."""


class ParseError(QuadStackError, ValueError, code=15, code_name="parse-error"):
    """Malformed text input: JSON, WKT, CSV (code 15)."""


class DimsOverflowError(QuadStackError, OverflowError, code=16, code_name="dims-overflow"):
    """Dimensions whose product overflows 64 bits or the limits (code 16)."""


class OutOfMemoryError(QuadStackError, MemoryError, code=17, code_name="out-of-memory"):
    """An allocation failed (code 17)."""


class NotFoundError(QuadStackError, LookupError, code=18, code_name="not-found"):
    """A named thing (variable, grid, attribute) does not exist (code 18)."""


def from_code(code: int, message: str) -> QuadStackError:
    """The exception for libqs error ``code`` with ``message`` (a QuadStackError with that
    code for a number this version does not know)."""
    cls = _BY_CODE.get(code)
    return cls(message) if cls is not None else QuadStackError(message, code)
