"""numpy -> QuadStack -> numpy is bit-exact, for every dtype and memory order, through
memory, files, bytes and pickle; lossy builds keep their stated bound."""

from __future__ import annotations

import pickle
import tracemalloc

import numpy as np
import pytest

import quadstack
from conftest import DTYPES, layered

ORDERS = [("C", "zyx"), ("F", "xyz"), ("C", "xyz"), ("F", "zyx")]


def in_order(zyx: np.ndarray, memory: str, axis_order: str) -> np.ndarray:
    """The volume as an array of the given memory order whose axes are `axis_order`."""
    perm = ["zyx".index(c) for c in axis_order]
    return np.asarray(zyx.transpose(perm), order=memory)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda t: np.dtype(t).name)
@pytest.mark.parametrize("memory,axis_order", ORDERS, ids=lambda v: v)
def test_round_trip_bit_exact(dtype, memory, axis_order):
    zyx = layered(dtype=dtype, seed=5)
    a = in_order(zyx, memory, axis_order)
    q = quadstack.from_array(a, axis_order=axis_order)
    assert q.shape == zyx.shape and q.dtype == np.dtype(dtype) and q.ndim == 3 and q.size == zyx.size
    back = q.to_array()
    assert back.dtype == np.dtype(dtype) and back.flags.c_contiguous
    np.testing.assert_array_equal(back, zyx)
    np.testing.assert_array_equal(q.to_array(axis_order), a)
    np.testing.assert_array_equal(np.asarray(q), zyx)


@pytest.mark.parametrize("memory,axis_order", [("C", "zyx"), ("F", "xyz")])
def test_no_copy_in_quadstack_order(memory, axis_order):
    # numpy reports its allocations to tracemalloc: a build that copied the 16 MB array
    # would show a peak of at least that size.
    zyx = layered((64, 256, 256), np.uint32, seed=2)
    a = in_order(zyx, memory, axis_order)
    assert a.nbytes == 16 << 20
    tracemalloc.start()
    try:
        quadstack.from_array(a, axis_order=axis_order)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < a.nbytes // 4


def test_other_orders_copy_once():
    zyx = layered((64, 256, 256), np.uint32, seed=2)
    a = in_order(zyx, "C", "xyz")  # x slowest: needs a transposed copy
    tracemalloc.start()
    try:
        q = quadstack.from_array(a, axis_order="xyz")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert a.nbytes <= peak < 2 * a.nbytes
    np.testing.assert_array_equal(q.to_array(), zyx)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda t: np.dtype(t).name)
def test_file_bytes_pickle(tmp_path, dtype):
    zyx = layered(dtype=dtype, seed=9)
    q = quadstack.from_array(zyx, nodata=0)
    path = tmp_path / "v.qs"
    q.save(path)
    assert not [p for p in tmp_path.iterdir() if p.name != "v.qs"]  # no temporary left behind
    r = quadstack.open(path)
    np.testing.assert_array_equal(r.to_array(), zyx)
    assert r.nodata == 0 and r.nbytes == q.nbytes and r.bpv == pytest.approx(q.bpv)
    assert r.to_bytes() == q.to_bytes() == path.read_bytes()
    np.testing.assert_array_equal(quadstack.from_bytes(q.to_bytes()).to_array(), zyx)
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(r)).to_array(), zyx)
    r.validate()


@pytest.mark.parametrize(
    "codec,block", [("raw", None), ("block", 4), ("block", 16), ("auto", None), ("rice", 8), ("best", None)]
)
def test_codecs_lossless(codec, block):
    zyx = layered((32, 40, 52), np.uint16, seed=4)
    q = quadstack.from_array(zyx, codec=codec, block_size=block, mipmaps=False)
    np.testing.assert_array_equal(q.to_array(), zyx)
    st = q.stats
    assert st["mipmap_bytes"] == 0 and st["voxels"] == zyx.size
    if codec == "raw":
        assert st["codecs"]["block"] == 0
    if codec == "rice":  # codec 5: no codec 4 records, and the file is format 1.1
        assert st["codecs"]["rice"] > 0 and st["codecs"]["block"] == 0
    elif block:
        assert st["codecs"][f"block_{block}"] == st["codecs"]["block"] > 0
    if codec in ("raw", "block", "auto"):
        assert st["codecs"]["rice"] == 0


def test_stats_and_metadata(qs_volume, volume):
    st = qs_volume.stats
    assert st["voxels"] == volume.size and st["bytes"]["total"] == qs_volume.nbytes
    assert st["bpv"] == pytest.approx(qs_volume.bpv) and st["mipmap_bytes"] > 0
    assert st["seconds"]["total"] > 0 and not st["lossy"]["lossy"]
    assert st["intervals"] == st["terminal_intervals"] + st["wildcard_intervals"]
    m = qs_volume.metadata
    assert m["creator"].startswith("quadstack-python") and m["source"]["format"] == "numpy"
    assert m["build"]["codec"] == "auto"
    # A file read back reports the structure (no timings).
    r = quadstack.from_bytes(qs_volume.to_bytes())
    rs = r.stats
    for k in ("nodes", "leaves", "intervals", "heightfields", "palette_size", "bpv", "mipmap_bytes"):
        assert rs[k] == st[k], k
    assert rs["seconds"]["total"] == 0


@pytest.mark.parametrize("max_error", [1, 3])
def test_lossy_height_bound(max_error):
    zyx = layered((48, 40, 44), np.uint8, seed=6, air=False)
    q = quadstack.from_array(zyx, max_error=max_error)
    st = q.stats["lossy"]
    assert st["lossy"] and st["max_height_error"] <= max_error
    back = q.to_array()
    # Every voxel's value occurs in its input column within max_error voxels along z.
    d = zyx.shape[0]
    changed = np.argwhere(back != zyx)
    assert len(changed) == st["changed_voxels"]
    for z, y, x in changed[:: max(1, len(changed) // 500)]:
        lo, hi = max(0, z - max_error), min(d, z + max_error + 1)
        assert back[z, y, x] in zyx[lo:hi, y, x]
    assert q.metadata["build"]["max_error"] == max_error


def test_quantized_float_field():
    rng = np.random.default_rng(0)
    base = layered((20, 16, 18), np.uint8, seed=8).astype(np.float64)
    field = 1.5 + base * 0.25 + rng.integers(0, 2, base.shape) * 0.25  # on a 0.25 grid above 1.5
    field[0, 0, :3] = np.nan
    q = quadstack.from_array(field, quantize=(1.5, 0.25))
    assert q.dtype == np.uint8 and q.nodata == 255 and q.quantization == (1.5, 0.25)
    back = q.to_array(dequantize=True)
    np.testing.assert_array_equal(np.isnan(back), np.isnan(field))
    np.testing.assert_allclose(back[~np.isnan(back)], field[~np.isnan(field)], rtol=0, atol=1e-12)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda t: np.dtype(t).name)
def test_compact_storage(tmp_path, dtype):
    """storage="compact" (what `qs convert` writes by default) is smaller, loads to the same
    voxels and writes the same bytes again; storage names are checked."""
    zyx = layered(dtype=dtype, seed=11)
    q = quadstack.from_array(zyx, nodata=0)
    path = tmp_path / "c.qs"
    q.save(path, storage="compact")
    data = path.read_bytes()
    assert data == q.to_bytes(storage="compact")
    assert len(data) < len(q.to_bytes())
    r = quadstack.open(path)
    np.testing.assert_array_equal(r.to_array(), zyx)
    assert r.to_bytes(storage="compact") == data
    np.testing.assert_array_equal(quadstack.from_bytes(r.to_bytes()).to_array(), zyx)
    r.validate()
    with pytest.raises(ValueError, match="storage must be"):
        q.to_bytes(storage="zip")
