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


class QuadStackError(Exception):
    """Base class of every error raised by quadstack.

    Attributes:
        code: the libqs ErrorCode number (see ``qs/status.h``).
        code_name: its stable short name, e.g. ``"checksum-mismatch"``.
    """

    code: int = 0
    code_name: str = "unknown"

    def __init__(self, message: str, code: int | None = None) -> None:
        super().__init__(message)
        if code is not None and code != type(self).code:
            self.code = code
            self.code_name = f"unknown-{code}"

    @property
    def message(self) -> str:
        """The library's message (the same as ``str(self)``)."""
        return str(self.args[0]) if self.args else ""


class InvalidArgumentError(QuadStackError, ValueError):
    """A caller-supplied value is out of its domain (code 1)."""

    code, code_name = 1, "invalid-argument"


class DtypeError(InvalidArgumentError, TypeError):
    """An array of a dtype quadstack cannot take (code 1, also a ``TypeError``)."""


class IoError(QuadStackError, OSError):
    """Opening, reading, writing, renaming or mapping a file failed (code 2)."""

    code, code_name = 2, "io-error"


class InvalidFileError(QuadStackError, ValueError):
    """Base class of the errors that reject a file's content (codes 3 to 12)."""


class BadMagicError(InvalidFileError):
    """Not a QuadStack file (code 3)."""

    code, code_name = 3, "bad-magic"


class UnsupportedVersionError(InvalidFileError):
    """A format major version newer than this reader (code 4)."""

    code, code_name = 4, "unsupported-version"


class TruncatedError(InvalidFileError):
    """A file or section shorter than its declared size (code 5)."""

    code, code_name = 5, "truncated"


class ChecksumMismatchError(InvalidFileError):
    """A section's checksum does not match its bytes (code 6)."""

    code, code_name = 6, "checksum-mismatch"


class CorruptFileError(InvalidFileError):
    """A structural field is out of range or inconsistent (code 7)."""

    code, code_name = 7, "corrupt"


class LimitExceededError(InvalidFileError):
    """A reader limit (dims, nodes, bytes) was exceeded (code 8)."""

    code, code_name = 8, "limit-exceeded"


class UnknownRequiredSectionError(InvalidFileError):
    """A required section this reader does not know (code 9)."""

    code, code_name = 9, "unknown-required-section"


class InvariantViolationError(InvalidFileError):
    """Interval tops not ordered or not ending at the volume's depth (code 10)."""

    code, code_name = 10, "invariant-violation"


class TreeCycleError(InvalidFileError):
    """A tree child link that does not point forward (code 11)."""

    code, code_name = 11, "tree-cycle"


class UnknownCodecError(InvalidFileError):
    """A heightfield codec id this reader does not know (code 12)."""

    code, code_name = 12, "unknown-codec"


class OutOfRangeError(QuadStackError, IndexError):
    """Query coordinates outside the volume (code 13)."""

    code, code_name = 13, "out-of-range"


class UnsupportedError(QuadStackError, NotImplementedError):
    """A valid request this build cannot serve (code 14)."""

    code, code_name = 14, "unsupported"


class ParseError(QuadStackError, ValueError):
    """Malformed text input: JSON, WKT, CSV (code 15)."""

    code, code_name = 15, "parse-error"


class DimsOverflowError(QuadStackError, OverflowError):
    """Dimensions whose product overflows 64 bits or the limits (code 16)."""

    code, code_name = 16, "dims-overflow"


class OutOfMemoryError(QuadStackError, MemoryError):
    """An allocation failed (code 17)."""

    code, code_name = 17, "out-of-memory"


class NotFoundError(QuadStackError, LookupError):
    """A named thing (variable, grid, attribute) does not exist (code 18)."""

    code, code_name = 18, "not-found"


_BY_CODE: dict[int, type[QuadStackError]] = {
    cls.code: cls
    for cls in (
        InvalidArgumentError,
        IoError,
        BadMagicError,
        UnsupportedVersionError,
        TruncatedError,
        ChecksumMismatchError,
        CorruptFileError,
        LimitExceededError,
        UnknownRequiredSectionError,
        InvariantViolationError,
        TreeCycleError,
        UnknownCodecError,
        OutOfRangeError,
        UnsupportedError,
        ParseError,
        DimsOverflowError,
        OutOfMemoryError,
        NotFoundError,
    )
}


def from_code(code: int, message: str) -> QuadStackError:
    """The exception for libqs error ``code`` with ``message`` (a QuadStackError with that
    code for a number this version does not know)."""
    cls = _BY_CODE.get(code)
    return cls(message) if cls is not None else QuadStackError(message, code)
