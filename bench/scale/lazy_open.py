"""Lazy access timings of a large .qs: xr.open_dataset(engine="quadstack", chunks={}),
one column .sel(), one column through the dask array, and a 256 x 256 column chunk.

    PYTHONPATH=build/python python bench/scale/lazy_open.py big.qs
Prints one JSON object (medians of 5 runs, seconds)."""

from __future__ import annotations

import json
import statistics
import sys
import time
import timeit

import numpy as np
import xarray as xr


def median_time(fn, n=5):
    return statistics.median(timeit.repeat(fn, number=1, repeat=n))


def main() -> None:
    path = sys.argv[1]
    t = time.perf_counter()
    ds = xr.open_dataset(path, engine="quadstack", chunks={})
    first_open = time.perf_counter() - t
    open_s = median_time(lambda: xr.open_dataset(path, engine="quadstack", chunks={}))
    v = ds["quadstack"]
    d, h, w = v.shape
    rng = np.random.default_rng(1)
    xs, ys = rng.integers(0, w, 5), rng.integers(0, h, 5)
    lazy = xr.open_dataset(path, engine="quadstack")["quadstack"]
    it = iter(zip(xs.tolist() * 2, ys.tolist() * 2))

    def column_lazy():
        x, y = next(it)
        lazy.isel(x=x, y=y).values

    it2 = iter(zip(xs.tolist() * 2, ys.tolist() * 2))

    def column_dask():
        x, y = next(it2)
        v.isel(x=x, y=y).values

    sel_lazy = median_time(column_lazy)
    sel_dask = median_time(column_dask)
    chunk = median_time(lambda: v[:, :256, :256].values, n=3)
    print(json.dumps({
        "file": path, "shape": [d, h, w], "voxels": d * h * w, "chunks": [list(c[:1]) for c in v.chunks],
        "first_open_seconds": first_open, "open_seconds": open_s,
        "column_sel_seconds": sel_lazy, "column_sel_dask_seconds": sel_dask,
        "chunk_256x256_seconds": chunk, "chunk_voxels_per_second": 256 * 256 * d / chunk,
    }))


if __name__ == "__main__":
    main()
