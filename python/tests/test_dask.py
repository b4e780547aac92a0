"""Tiled build on Dask (same bytes on every scheduler), lazy xarray access (backend,
to_xarray(chunks=...)) and the in-memory decode limit."""

from __future__ import annotations

import numpy as np
import pytest

import quadstack
from conftest import layered

dask = pytest.importorskip("dask")
da = pytest.importorskip("dask.array")
xr = pytest.importorskip("xarray")
import quadstack.dask  # noqa: E402  (needs dask)


@pytest.fixture(scope="module")
def volume() -> np.ndarray:
    return layered(shape=(21, 70, 100), dtype=np.uint16, seed=4)


def test_tile_grid_is_the_quadtree_at_one_depth():
    grid = quadstack.dask.tile_grid((5, 100, 70), 32)
    assert sum(w * h for (_, _, w, h) in grid) == 100 * 70
    assert all(w <= 32 and h <= 32 for (_, _, w, h) in grid)
    with pytest.raises(quadstack.InvalidArgumentError):
        quadstack.dask.tile_grid((5, 100, 70), 30)


def test_same_bytes_on_every_scheduler_and_every_voxel(volume, tmp_path):
    import quadstack.dask as qd

    arr = da.from_array(volume, chunks=(21, 23, 31))  # chunks that do not match the tiles
    with dask.config.set(scheduler="sync"):
        ref = qd.build(arr, tmp_path / "sync.qs", tile=32, progress=False)
    with dask.config.set(scheduler="threads", num_workers=2):
        threads = qd.build(arr, tmp_path / "threads.qs", tile=32, progress=False, threads_per_tile=2)
    one = (tmp_path / "sync.qs").read_bytes()
    assert one == (tmp_path / "threads.qs").read_bytes()
    assert ref.to_bytes() == threads.to_bytes()
    back = quadstack.open(tmp_path / "sync.qs", check_invariant=True)
    np.testing.assert_array_equal(back.to_array(), volume)
    # A numpy input gives the same file.
    qd.build(volume, tmp_path / "np.qs", tile=32, progress=False)
    assert (tmp_path / "np.qs").read_bytes() == one

    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as cluster, distributed.Client(cluster):
        qd.build(arr, tmp_path / "cluster.qs", tile=32, progress=False)
    assert (tmp_path / "cluster.qs").read_bytes() == one


def test_xarray_dataset_input_keeps_coordinates_and_flags(volume, tmp_path):
    import quadstack.dask as qd

    d, h, w = volume.shape
    ds = xr.Dataset(
        {
            "lithok": xr.DataArray(
                da.from_array(volume, chunks=(d, 35, 50)),
                dims=("z", "y", "x"),
                coords={"z": -20 + 0.5 * np.arange(d), "y": 400 + 10.0 * np.arange(h), "x": 100 + 10.0 * np.arange(w)},
                attrs={"flag_values": [1, 2], "flag_meanings": "sand clay"},
            ),
            "other": xr.DataArray(np.zeros(3), dims=("t",)),
        }
    )
    q = qd.build(ds, tmp_path / "ds.qs", tile=64, progress=False, mipmaps=False)
    np.testing.assert_array_equal(q.to_array(), volume)
    assert q.georef is not None and [a.name for a in q.attributes][:2] == ["sand", "clay"]
    back = quadstack.open(tmp_path / "ds.qs").to_xarray()
    np.testing.assert_allclose(back["x"].values, ds["x"].values)


def test_to_xarray_chunks_is_lazy_box_decodes(volume):
    q = quadstack.from_array(volume)
    lazy = q.to_xarray(chunks={})
    assert lazy.chunks == ((21,), (70,), (100,)) or lazy.data.chunksize == (21, 70, 100)
    small = q.to_xarray(chunks={"y": 16, "x": 32})
    assert small.data.chunksize == (21, 16, 32)
    np.testing.assert_array_equal(small.values, volume)
    np.testing.assert_array_equal(small.isel(x=7, y=9).values, volume[:, 9, 7])


@pytest.mark.filterwarnings("ignore:The specified chunks separate")
def test_open_dataset_engine_is_lazy_and_exact(volume, tmp_path):
    path = tmp_path / "m.qs"
    quadstack.from_array(volume, georef={"origin": (0, 0, 0), "spacing": (2, 2, 1)}).save(path)
    ds = xr.open_dataset(path, engine="quadstack")
    v = ds["quadstack"]
    assert v.shape == volume.shape and v.dtype == volume.dtype
    assert not isinstance(v.variable._data, np.ndarray)  # nothing decoded yet
    np.testing.assert_array_equal(v.isel(x=5, y=6).values, volume[:, 6, 5])
    np.testing.assert_array_equal(v.sel(x=11.0, y=13.0, method="nearest").values, volume[:, 6, 5])
    chunked = xr.open_dataset(path, engine="quadstack", chunks={})
    assert chunked["quadstack"].data.chunksize == (21, 70, 100)
    np.testing.assert_array_equal(chunked["quadstack"].values, volume)
    with dask.config.set(scheduler="processes", num_workers=2):  # the array pickles as the path
        np.testing.assert_array_equal(
            xr.open_dataset(path, engine="quadstack", chunks={"y": 35})["quadstack"][:, 10:40].values, volume[:, 10:40]
        )


def test_dense_decodes_refuse_above_the_limit(volume):
    q = quadstack.from_array(volume)
    old = quadstack.decode_limit()
    try:
        quadstack.set_decode_limit(1000)
        with pytest.raises(quadstack.LimitExceededError, match="needs 294000 bytes"):
            q.to_array()
        with pytest.raises(quadstack.LimitExceededError):
            q[:, :, :]
        assert q[:, 3, 4].shape == (21,)  # 42 bytes
        np.testing.assert_array_equal(q.to_array(max_bytes=volume.nbytes), volume)
    finally:
        quadstack.set_decode_limit(old)
    assert quadstack.decode_limit() == old == 2 << 30
