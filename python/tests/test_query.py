"""Queries against numpy on the dense array: point samples, box slices, boreholes and
layer surfaces."""

from __future__ import annotations

import numpy as np
import pytest

import quadstack
from conftest import DTYPES, layered


@pytest.fixture(scope="module")
def big(big_volume):
    return quadstack.from_array(big_volume), big_volume


def test_sample_1e5_random_points(big):
    q, a = big
    d, h, w = a.shape
    rng = np.random.default_rng(42)
    pts = np.column_stack([rng.integers(0, w, 100_000), rng.integers(0, h, 100_000), rng.integers(0, d, 100_000)])
    got = q.sample(pts)
    assert got.dtype == a.dtype and got.shape == (100_000,)
    np.testing.assert_array_equal(got, a[pts[:, 2], pts[:, 1], pts[:, 0]])
    # Continuous voxel coordinates: the voxel whose unit cube holds the point.
    f = pts + rng.random(pts.shape) * 0.999
    np.testing.assert_array_equal(q.sample(f), a[pts[:, 2], pts[:, 1], pts[:, 0]])
    # Any leading shape; one thread gives the same.
    np.testing.assert_array_equal(q.sample(pts.reshape(100, 1000, 3), threads=1).ravel(), got)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda t: np.dtype(t).name)
def test_sample_every_dtype(dtype):
    a = layered(dtype=dtype, seed=12)
    q = quadstack.from_array(a)
    d, h, w = a.shape
    zz, yy, xx = np.meshgrid(np.arange(d), np.arange(h), np.arange(w), indexing="ij")
    pts = np.stack([xx, yy, zz], axis=-1)
    np.testing.assert_array_equal(q.sample(pts), a)


def test_sample_outside(qs_volume, volume):
    d, h, w = volume.shape
    pts = np.array([[0, 0, 0], [w, 0, 0], [-1, 2, 3], [1, 1, d], [w - 1, h - 1, d - 1]])
    with pytest.raises(quadstack.OutOfRangeError, match=r"point 1 \(37, 0, 0\) is outside the volume") as e:
        qs_volume.sample(pts)
    assert e.value.code == 13 and isinstance(e.value, IndexError)
    got = qs_volume.sample(pts, outside=99)
    np.testing.assert_array_equal(got, [volume[0, 0, 0], 99, 99, 99, volume[d - 1, h - 1, w - 1]])
    np.testing.assert_array_equal(qs_volume.sample(np.array([[np.nan, 0, 0], [1e30, 0, 0]]), outside=7), [7, 7])
    with pytest.raises(quadstack.InvalidArgumentError, match="shape"):
        qs_volume.sample(np.zeros((4, 2)))
    with pytest.raises(quadstack.InvalidArgumentError, match="does not fit"):
        qs_volume.sample(pts, outside=256)


SLICES = [
    np.s_[:, :, :],
    np.s_[3:11, 2:20, 5:30],
    np.s_[::2, ::3, ::5],
    np.s_[::-1, :, :],
    np.s_[-5:, -7:-2, -30:],
    np.s_[20:3:-3, ::-4, 30:1:-7],
    np.s_[5, :, :],
    np.s_[:, -1, :],
    np.s_[:, :, 7],
    np.s_[2, 3, 4],
    np.s_[-1, -1, -1],
    np.s_[..., 4],
    np.s_[1, ...],
    np.s_[1, ..., 3:9],
    np.s_[4],
    np.s_[1:3],
    np.s_[5:5, :, :],
    np.s_[10:2, :, :],
    np.s_[:, 100:, :],
    np.s_[::7, 28::-9, -1::-36],
]


@pytest.mark.parametrize("key", SLICES, ids=repr)
def test_slices_equal_numpy(qs_volume, volume, key):
    got = qs_volume[key]
    want = volume[key]
    assert np.shape(got) == np.shape(want)
    np.testing.assert_array_equal(got, want)
    assert np.asarray(got).dtype == volume.dtype


@pytest.mark.parametrize(
    "key,error,match",
    [
        (np.s_[24, :, :], quadstack.OutOfRangeError, "out of bounds for axis 0"),
        (np.s_[:, -30, :], quadstack.OutOfRangeError, "out of bounds for axis 1"),
        (np.s_[:, :, :, 0], IndexError, "too many indices"),
        (np.s_[..., ...], IndexError, "single ellipsis"),
        (np.s_[None, :, :], IndexError, "integers, slices"),
        (np.s_[[1, 2], :, :], IndexError, "qs.sample"),
        (np.s_[np.array([1, 2]), :, :], IndexError, "qs.sample"),
        (np.s_[True, :, :], IndexError, "integers, slices"),
        (np.s_[1.5, :, :], IndexError, "integers, slices"),
    ],
    ids=repr,
)
def test_unsupported_or_bad_indices(qs_volume, key, error, match):
    with pytest.raises(error, match=match):
        qs_volume[key]


def dense_runs(col: np.ndarray) -> list[tuple[int, int, int]]:
    """(value, bottom, top) runs of a dense column, bottom-up."""
    runs, start = [], 0
    for k in range(1, len(col) + 1):
        if k == len(col) or col[k] != col[start]:
            runs.append((int(col[start]), start, k))
            start = k
    return runs


def test_borehole_equals_dense_column(qs_volume, volume):
    d, h, w = volume.shape
    names = {1: "Sand", 2: "Clay", 3: "Peat", 4: "Gravel", 5: "Silt"}
    for x, y in [(0, 0), (10, 7), (w - 1, h - 1), (20, 3), (36, 0)]:
        b = qs_volume.borehole(x, y, frame=False)
        assert b.dtype.names == ("unit", "top", "bottom", "thickness", "name")
        want = dense_runs(volume[:, y, x])[::-1]  # top-down
        assert [(int(r["unit"]), int(r["bottom"]), int(r["top"])) for r in b] == want
        np.testing.assert_array_equal(b["thickness"], b["top"] - b["bottom"])
        assert list(b["name"]) == [names.get(v, "") for v, _, _ in want]
        # The runs rebuild the dense column.
        col = np.zeros(d, volume.dtype)
        for r in b:
            col[int(r["bottom"]) : int(r["top"])] = r["unit"]
        np.testing.assert_array_equal(col, volume[:, y, x])
    with pytest.raises(quadstack.OutOfRangeError, match="outside the volume"):
        qs_volume.borehole(w, 0)


def test_borehole_dataframe(qs_volume, volume):
    pd = pytest.importorskip("pandas")
    df = qs_volume.borehole(10.7, 7.2)
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["unit", "top", "bottom", "thickness", "name"]
    assert df.attrs["column"] == (10, 7)
    rec = qs_volume.borehole(10, 7, frame=False)
    np.testing.assert_array_equal(df["unit"].to_numpy(), rec["unit"])
    assert list(df["name"]) == list(rec["name"])


def numpy_surface(a: np.ndarray, value: int, which: str) -> np.ndarray:
    """Envelope top / bottom of `value` per column, NaN where absent."""
    d = a.shape[0]
    present = a == value
    anyp = present.any(axis=0)
    if which == "top":
        z = d - np.argmax(present[::-1], axis=0)
    else:
        z = np.argmax(present, axis=0)
    return np.where(anyp, z.astype(np.float64), np.nan)


@pytest.mark.parametrize("which", ["top", "bottom"])
def test_surface_equals_numpy(qs_volume, volume, which):
    for value in np.unique(volume):
        s = qs_volume.surface(int(value), which)
        assert s.z.shape == volume.shape[1:] and s.z.dtype == np.float64 and s.which == which
        np.testing.assert_array_equal(s.z, numpy_surface(volume, int(value), which))
    s = qs_volume.surface("sand", which)  # by name, case-insensitively
    assert s.value == 1 and s.name == "Sand" and s.geotransform is None
    np.testing.assert_array_equal(s.z, numpy_surface(volume, 1, which))


def test_surface_errors(qs_volume):
    with pytest.raises(quadstack.NotFoundError, match="no unit named 'Basalt'.*Sand \\(1\\)"):
        qs_volume.surface("Basalt")
    with pytest.raises(quadstack.InvalidArgumentError, match="which must be"):
        qs_volume.surface(1, "middle")
    with pytest.raises(quadstack.InvalidArgumentError, match="no georeference"):
        qs_volume.surface(1, coords="world")
    absent = qs_volume.surface(200)
    assert np.isnan(absent.z).all()
