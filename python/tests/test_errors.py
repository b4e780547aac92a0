"""Bad arrays, bad files and the exception classes: every libqs error code maps to its
QuadStackError subclass, with the library's message and code."""

from __future__ import annotations

import numpy as np
import pytest

import quadstack
from quadstack import _core, _errors

ALL_CODES = range(1, 19)


def test_every_code_has_its_class():
    for code in ALL_CODES:
        e = _errors.from_code(code, "msg")
        assert isinstance(e, quadstack.QuadStackError)
        assert type(e) is not quadstack.QuadStackError
        assert e.code == code and e.code_name == _core.error_code_name(code) and str(e) == "msg"
    unknown = _errors.from_code(99, "later")
    assert type(unknown) is quadstack.QuadStackError and unknown.code == 99


@pytest.mark.parametrize(
    "cls,builtin",
    [
        (quadstack.InvalidArgumentError, ValueError),
        (quadstack.IoError, OSError),
        (quadstack.CorruptFileError, ValueError),
        (quadstack.OutOfRangeError, IndexError),
        (quadstack.UnsupportedError, NotImplementedError),
        (quadstack.NotFoundError, LookupError),
        (quadstack.OutOfMemoryError, MemoryError),
        (quadstack.DtypeError, TypeError),
    ],
)
def test_builtin_bases(cls, builtin):
    assert issubclass(cls, builtin) and issubclass(cls, quadstack.QuadStackError)


def test_four_d_array():
    with pytest.raises(quadstack.InvalidArgumentError, match=r"3D array, got 4D with shape \(2, 3, 4, 5\)") as e:
        quadstack.from_array(np.zeros((2, 3, 4, 5), np.uint8))
    assert isinstance(e.value, ValueError) and e.value.code == 1


def test_two_d_array():
    with pytest.raises(quadstack.InvalidArgumentError, match="got 2D"):
        quadstack.from_array(np.zeros((3, 4), np.uint8))


def test_float_without_quantize():
    with pytest.raises(quadstack.DtypeError, match="float64.*quantize") as e:
        quadstack.from_array(np.zeros((2, 3, 4)))
    assert isinstance(e.value, TypeError) and isinstance(e.value, ValueError)


@pytest.mark.parametrize("dtype", [np.int64, np.int8, np.uint64, np.bool_, np.float32, np.complex64])
def test_other_dtypes_named(dtype):
    with pytest.raises(quadstack.DtypeError, match=np.dtype(dtype).name):
        quadstack.from_array(np.zeros((2, 3, 4), dtype))


@pytest.mark.parametrize("shape", [(0, 3, 4), (2, 0, 4), (2, 3, 0)])
def test_empty_array(shape):
    with pytest.raises(quadstack.InvalidArgumentError, match=r"non-empty array, got shape"):
        quadstack.from_array(np.zeros(shape, np.uint8))


def test_bad_options(volume):
    with pytest.raises(quadstack.InvalidArgumentError, match="codec must be"):
        quadstack.from_array(volume, codec="zstd")
    with pytest.raises(quadstack.InvalidArgumentError, match="block_size must be 4, 8 or 16"):
        quadstack.from_array(volume, block_size=5)
    with pytest.raises(quadstack.InvalidArgumentError, match="axis_order"):
        quadstack.from_array(volume, axis_order="zyy")
    with pytest.raises(quadstack.InvalidArgumentError, match=r"nodata=300 does not fit the dtype uint8"):
        quadstack.from_array(volume, nodata=300)
    with pytest.raises(quadstack.InvalidArgumentError, match="quantize"):
        quadstack.from_array(volume.astype(float), quantize=0)


def test_missing_file(tmp_path):
    with pytest.raises(quadstack.IoError) as e:
        quadstack.open(tmp_path / "nope.qs")
    assert isinstance(e.value, OSError) and e.value.code == 2 and "nope.qs" in str(e.value)


def test_not_a_quadstack(tmp_path):
    p = tmp_path / "text.qs"
    p.write_bytes(b"this is not a QuadStack file at all, just some text" * 4)
    with pytest.raises(quadstack.BadMagicError) as e:
        quadstack.open(p)
    assert e.value.code == 3 and isinstance(e.value, quadstack.InvalidFileError)


def test_truncated(qs_volume):
    data = qs_volume.to_bytes()
    with pytest.raises(quadstack.TruncatedError):
        quadstack.from_bytes(data[: len(data) // 2])


def test_checksum_mismatch(qs_volume):
    data = bytearray(qs_volume.to_bytes())
    # The directory follows the 64-byte header: 32 bytes per section (id, flags, offset, ...).
    entry = next(64 + 32 * i for i in range(16) if data[64 + 32 * i : 68 + 32 * i] == b"HDAT")
    offset = int.from_bytes(data[entry + 8 : entry + 16], "little")
    data[offset] ^= 0xFF  # a heightfield byte
    with pytest.raises(quadstack.ChecksumMismatchError) as e:
        quadstack.from_bytes(bytes(data))
    assert e.value.code == 6 and "checksum" in str(e.value)


def test_wrapping_a_non_core():
    with pytest.raises(quadstack.InvalidArgumentError):
        quadstack.QuadStack(object())
