"""Hostile arguments and files: clear ValueErrors instead of nanobind's TypeError, writers
that refuse what the reader rejects, FIFOs refused at once, reading instead of mapping,
and slicing whose cost does not grow with the axis length."""

from __future__ import annotations

import os
import signal
import struct
import subprocess
import sys
import time

import numpy as np
import pytest

import quadstack
from conftest import layered

# --- a tiny file declaring a huge volume, written by hand (format-spec §3-§5) ----------

_P1, _P2, _P3, _P4, _P5 = (
    0x9E3779B185EBCA87,
    0xC2B2AE3D27D4EB4F,
    0x165667B19E3779F9,
    0x85EBCA77C2B2AE63,
    0x27D4EB2F165667C5,
)
_M = (1 << 64) - 1


def _rotl(x: int, r: int) -> int:
    return ((x << r) | (x >> (64 - r))) & _M


def _round(acc: int, lane: int) -> int:
    return (_rotl((acc + lane * _P2) & _M, 31) * _P1) & _M


def xxh64(data: bytes, seed: int = 0) -> int:
    """XXH64 (the format's checksum), straight from its specification."""
    n, i = len(data), 0
    if n >= 32:
        v = [(seed + _P1 + _P2) & _M, (seed + _P2) & _M, seed, (seed - _P1) & _M]
        while i + 32 <= n:
            for k in range(4):
                v[k] = _round(v[k], struct.unpack_from("<Q", data, i + 8 * k)[0])
            i += 32
        h = (_rotl(v[0], 1) + _rotl(v[1], 7) + _rotl(v[2], 12) + _rotl(v[3], 18)) & _M
        for k in range(4):
            h = ((h ^ _round(0, v[k])) * _P1 + _P4) & _M
    else:
        h = (seed + _P5) & _M
    h = (h + n) & _M
    while i + 8 <= n:
        h = ((_rotl(h ^ _round(0, struct.unpack_from("<Q", data, i)[0]), 27)) * _P1 + _P4) & _M
        i += 8
    if i + 4 <= n:
        h = (_rotl(h ^ (struct.unpack_from("<I", data, i)[0] * _P1) & _M, 23) * _P2 + _P3) & _M
        i += 4
    while i < n:
        h = (_rotl(h ^ (data[i] * _P5) & _M, 11) * _P1) & _M
        i += 1
    h ^= h >> 33
    h = (h * _P2) & _M
    h ^= h >> 29
    h = (h * _P3) & _M
    return h ^ (h >> 32)


def bomb_bytes(w: int = 1 << 18, h: int = 1 << 18, d: int = 1 << 26) -> bytes:
    """A valid 452-byte file: one root leaf, one interval with the inline top d."""
    sections = [
        (b"TREE", struct.pack("<4I", 0, 0, 0, 1)),
        (b"GSTK", struct.pack("<2I", 0, 0x80000000 | d)),
        (b"HDIR", bytes(16)),
        (b"HDAT", b""),
        (b"PALT", struct.pack("<I", 7)),
    ]
    offsets, cursor = [], 64 + 32 * len(sections)
    for _, body in sections:
        cursor = (cursor + 63) // 64 * 64
        offsets.append(cursor)
        cursor += len(body)
    size = cursor
    head = b"\x89QSTK\r\n\x1a" + struct.pack("<HHIIIIB3xIIQQ", 1, 0, 0, w, h, d, 1, 0, len(sections), 64, size)
    directory = b"".join(
        struct.pack("<4sIQQQ", sid, 1, off, len(body), xxh64(body)) for (sid, body), off in zip(sections, offsets)
    )
    out = bytearray(head + struct.pack("<Q", xxh64(head + directory)) + directory)
    for (_, body), off in zip(sections, offsets):
        out += bytes(off - len(out)) + body
    return bytes(out)


def test_bomb_is_the_issue_file():
    q = quadstack.from_bytes(bomb_bytes())
    assert q.shape == (1 << 26, 1 << 18, 1 << 18) and len(bomb_bytes()) == 452
    t0 = time.perf_counter()
    q.validate()  # full validation: per node rectangle, not per column
    assert time.perf_counter() - t0 < 2


def test_slicing_cost_is_independent_of_the_axis_length():
    q = quadstack.from_bytes(bomb_bytes())
    t0 = time.perf_counter()
    assert q[5, 7, 0:3].tolist() == [7, 7, 7]
    assert q[-1, ::-(1 << 17), 0].tolist() == [7, 7]
    with pytest.raises((MemoryError, quadstack.LimitExceededError)):
        q[:, :, 0:1]  # 2^44 voxels: refused at once (decode limit or allocation)
    assert time.perf_counter() - t0 < 1


# --- argument errors --------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"max_error": -1}, r"max_error must be an integer in 0\.\.4294967295 \(got -1\)"),
        ({"threads": -1}, r"threads must be an integer in 0\.\.4294967295 \(got -1\)"),
        ({"nodata": -1}, r"nodata must be an integer in 0\.\.4294967295 \(got -1\)"),
        ({"nodata": 300}, r"nodata=300 does not fit the dtype uint8 \(0\.\.255\)"),
        ({"min_thickness": 2**40}, r"min_thickness must be an integer"),
        ({"block_size": -4}, r"block_size must be an integer"),
        ({"max_error": 1.5}, r"max_error must be an integer .*got 1\.5"),
    ],
)
def test_from_array_argument_errors(kwargs, message):
    with pytest.raises(quadstack.InvalidArgumentError, match=message) as e:
        quadstack.from_array(layered(), **kwargs)
    assert isinstance(e.value, ValueError) and not isinstance(e.value, TypeError)


def test_query_argument_errors():
    q = quadstack.from_array(layered())
    for call in (
        lambda: q.to_array(threads=-1),
        lambda: q.sample([[0, 0, 0]], threads=-1),
        lambda: q.render((8, 8), threads=-1),
        lambda: q.render((8, 8), view=-1),
        lambda: q.sample([[99, 0, 0]], outside=-1),
    ):
        with pytest.raises(quadstack.InvalidArgumentError):
            call()
    # Unit values (or names) name their argument.
    for call, name in (
        (lambda: q.surface(-1), "attr"),
        (lambda: q.surface(2**40), "attr"),
        (lambda: q.unit_value(-1), "unit"),
        (lambda: q.render((8, 8), hide=[-1]), "hide"),
        (lambda: q.render((8, 8), opacity={-1: 0.5}), "opacity"),
        (lambda: q.render((8, 8), colors={2**33: (1, 0, 0)}), "colors"),
        (lambda: q.render((8, 8), visible={-2: False}), "visible"),
    ):
        message = rf"^{name} must be an integer in 0\.\.4294967295 \(got -?\d+\)$"
        with pytest.raises(quadstack.InvalidArgumentError, match=message) as e:
            call()
        assert not isinstance(e.value, TypeError)


# --- writers refuse what the reader rejects ---------------------------------------------


def test_attributes_that_do_not_fit_are_refused():
    with pytest.raises(quadstack.InvalidArgumentError, match=r"attribute value 300 does not fit the dtype uint8"):
        quadstack.from_array(layered(), attributes={300: "x"})
    q = quadstack.from_array(layered())
    with pytest.raises(quadstack.InvalidArgumentError, match="attribute value 300"):
        q.attributes = {300: "x"}


def test_non_finite_georef_is_refused(tmp_path):
    for origin in ((float("nan"), 0, 0), (0, float("inf"), 0)):
        with pytest.raises(quadstack.InvalidArgumentError, match="non-finite"):
            quadstack.from_array(layered(), georef={"origin": origin, "spacing": (1, 1, 1)})
    q = quadstack.from_array(layered())
    with pytest.raises(quadstack.InvalidArgumentError, match="non-finite"):
        q.georef = {"origin": (0, 0, 0), "spacing": (1, 1, 1), "rotation": float("nan")}


def test_save_refuses_what_the_reader_rejects(tmp_path):
    # Past the Python checks (the core object directly): libqs's serialize refuses it.
    q = quadstack.from_array(layered())
    q._core.attributes = [quadstack.Attribute(300, "x")]
    p = tmp_path / "bad.qs"
    with pytest.raises(quadstack.InvalidArgumentError, match="attribute value 300 does not fit"):
        q.save(p)
    assert not p.exists() and os.listdir(tmp_path) == []


# --- files: FIFOs, reading instead of mapping -------------------------------------------


@pytest.mark.parametrize("mmap", [True, False])
def test_fifo_is_refused_at_once(tmp_path, mmap):
    fifo = tmp_path / "f.qs"
    os.mkfifo(fifo)
    code = (
        "import quadstack, sys\n"
        "try:\n"
        f"    quadstack.open(sys.argv[1], mmap={mmap})\n"
        "except quadstack.IoError as e:\n"
        "    print('IoError:', e)\n"
    )
    r = subprocess.run([sys.executable, "-c", code, str(fifo)], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    assert "IoError:" in r.stdout and "FIFO" in r.stdout


def test_read_instead_of_map_survives_truncation(tmp_path):
    a = layered()
    p = tmp_path / "a.qs"
    quadstack.from_array(a).save(p)
    q = quadstack.open(p, mmap=False)
    with open(p, "r+b") as f:  # what `cp other.qs a.qs` does to an open file: truncate in place
        f.truncate(0)
    np.testing.assert_array_equal(q.to_array(), a)


def test_mapped_file_truncated_underneath_gets_sigbus(tmp_path):
    # What mmap=False avoids (the test above): the same truncation under a mapping kills
    # the process with SIGBUS, as the docstring of open() and the README say.
    a = layered()
    p = tmp_path / "a.qs"
    quadstack.from_array(a).save(p)
    code = (
        "import quadstack, sys\n"
        "q = quadstack.open(sys.argv[1])\n"
        "open(sys.argv[1], 'r+b').truncate(0)\n"
        "q.to_array()\n"
    )
    r = subprocess.run([sys.executable, "-c", code, str(p)], capture_output=True, text=True, timeout=60)
    assert r.returncode == -signal.SIGBUS, (r.returncode, r.stderr)


# --- output arrays ------------------------------------------------------------------------


def test_output_arrays_are_checked():
    # The compiled module's output arguments: a read-only, misshapen or non-contiguous
    # array is an InvalidArgumentError naming `out` (not nanobind's TypeError), and never
    # silently replaced by a converted copy.
    q = quadstack.from_array(layered())
    core = q._core
    d, h, w = q.shape
    ro = np.zeros((d, h, w), q.dtype)
    ro.flags.writeable = False
    points = np.zeros((4, 3), np.int64)
    ro_values = np.zeros(4, q.dtype)
    ro_values.flags.writeable = False
    ro_points = np.zeros((4, 3))
    ro_points.flags.writeable = False
    read_only = r"^out must be a writable array \(got a read-only one: flags\.writeable is False\)$"
    for call in (
        lambda: core.decode_box_into((0, 0, 0), (w, h, d), ro),
        lambda: core.sample_voxel(points, ro_values),
        lambda: core.sample_world(points.astype(float), ro_values),
        lambda: core.lonlat_to_crs(points.astype(float), ro_points),
        lambda: core.crs_to_lonlat(points.astype(float), ro_points),
    ):
        with pytest.raises(quadstack.InvalidArgumentError, match=read_only) as e:
            call()
        assert isinstance(e.value, ValueError) and not isinstance(e.value, TypeError)
    wide = np.zeros((d, h, 2 * w), q.dtype)
    with pytest.raises(
        quadstack.InvalidArgumentError,
        match=rf"^out must be a C-contiguous 3D array \(got ndarray of shape \({d}, {h}, {w}\), not C-contiguous\)$",
    ):
        core.decode_box_into((0, 0, 0), (w, h, d), wide[:, :, ::2])
    assert not wide.any()
    with pytest.raises(quadstack.InvalidArgumentError, match=r"^out must be a C-contiguous 1D array \(got list\)$"):
        core.sample_voxel(points, [0, 0, 0, 0])
    with pytest.raises(quadstack.InvalidArgumentError, match=r"out must be a C-contiguous float64 array of shape \(n, 3\)"):
        core.lonlat_to_crs(points.astype(float), np.zeros((4, 2)))
    out = np.zeros((d, h, w), q.dtype)  # a good one still works
    core.decode_box_into((0, 0, 0), (w, h, d), out)
    np.testing.assert_array_equal(out, q.to_array())
