"""Zarr v3 as a storage peer of the benchmark (what many GIS and climate pipelines keep):
the dense grid as one Zarr v3 array with Blosc/zstd chunks, written and read through the
`zarr` package (Python), measured like the suite's representations.

Usage: zarr_rows.py SPEC.json. The spec (written by bench/src/zarr.cpp) names the raw
volume (x fastest, then y, then z), its dims [w, h, d], type and nodata (Zarr's fill
value, else 0: chunks holding only it are not stored), the chunk side, the Blosc level, a
work folder, the query points and columns, how many full decodes to time, and
`sizes_only` (the store's size and the lossless check only). Prints one JSON object with rows {metric, value, unit, samples, min, max}, the
metric names of bench/src/measure.cpp:

- file_bytes (the store's files: zarr.json and the chunk files), file_bpv, file_pct_dense;
- build_s: writing the store (one build);
- decode_s / decode_mvoxel_s: arr[...] (median of the decodes), checked against the input;
- point_random_ns / point_coherent_ns: arr[z, y, x] one at a time, in batches of 100
  (median, min and max per query over the batches); zarr keeps no decoded chunks, so every
  query reads and decompresses its chunk;
- column_decode_us / column_decode_mvoxel_s: arr[:, y, x].

Timings are through Python (the zarr package and numcodecs' Blosc), from the page cache.
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import sys
import time

import numpy as np
import zarr
from zarr.codecs import BloscCodec, BloscShuffle

BATCH = 100


def rows_of(metric, values, unit):
    return {
        "metric": metric,
        "value": statistics.median(values),
        "unit": unit,
        "samples": len(values),
        "min": min(values),
        "max": max(values),
    }


def batches(n, fn):
    """Per-item seconds of fn(i) over batches of BATCH calls."""
    out = []
    for b in range(0, n, BATCH):
        e = min(n, b + BATCH)
        t0 = time.perf_counter()
        for i in range(b, e):
            fn(i)
        out.append((time.perf_counter() - t0) / (e - b))
    return out


def main() -> int:
    spec = json.load(open(sys.argv[1]))
    w, h, d = spec["dims"]
    dtype = np.dtype({"u8": np.uint8, "u16": np.uint16, "u32": np.uint32}[spec["type"]])
    vol = np.fromfile(spec["raw"], dtype=dtype).reshape(d, h, w)
    c = int(spec["chunk"])
    store = os.path.join(spec["workdir"], spec["name"] + ".zarr")
    shutil.rmtree(store, ignore_errors=True)
    rows = []
    try:
        shuffle = BloscShuffle.shuffle if dtype.itemsize > 1 else BloscShuffle.noshuffle
        t0 = time.perf_counter()
        arr = zarr.create_array(
            store=store,
            shape=vol.shape,
            chunks=(min(c, d), min(c, h), min(c, w)),
            dtype=dtype,
            compressors=BloscCodec(cname="zstd", clevel=int(spec["clevel"]), shuffle=shuffle),
            fill_value=int(spec["nodata"]) if spec.get("nodata") is not None else 0,
            zarr_format=3,
            overwrite=True,
        )
        arr[...] = vol
        build = time.perf_counter() - t0
        size = sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(store) for f in fs)
        voxels = vol.size
        rows.append({"metric": "build_s", "value": build, "unit": "s", "samples": 1, "min": build, "max": build})
        rows.append({"metric": "file_bytes", "value": size, "unit": "bytes"})
        rows.append({"metric": "file_bpv", "value": size * 8.0 / voxels, "unit": "bpv"})
        rows.append({"metric": "file_pct_dense", "value": 100.0 * size / vol.nbytes, "unit": "%"})

        arr = zarr.open_array(store, mode="r")
        sizes_only = bool(spec.get("sizes_only"))
        decodes = []
        for _ in range(1 if sizes_only else int(spec["decodes"])):
            t0 = time.perf_counter()
            back = arr[...]
            decodes.append(time.perf_counter() - t0)
        if not np.array_equal(back, vol):
            print("zarr: the decode differs from the input", file=sys.stderr)
            return 1
        rows.append({"metric": "lossless_verified", "value": 1, "unit": "flag"})
        if sizes_only:
            rows = [r for r in rows if r["metric"] != "build_s"]
            print(json.dumps({"zarr_version": zarr.__version__, "rows": rows}))
            return 0
        rows.append(rows_of("decode_s", decodes, "s"))
        rows.append(rows_of("decode_mvoxel_s", [voxels / s / 1e6 for s in decodes], "Mvoxel/s"))

        for kind in ("random", "coherent"):
            pts = np.asarray(spec["points_" + kind], dtype=np.int64).reshape(-1, 3)
            got = np.empty(len(pts), dtype=np.int64)

            def point(i, pts=pts, got=got):
                x, y, z = pts[i]
                got[i] = arr[z, y, x]

            per = batches(len(pts), point)
            if not np.array_equal(got, vol[pts[:, 2], pts[:, 1], pts[:, 0]]):
                print(f"zarr: {kind} point answers differ from the input", file=sys.stderr)
                return 1
            rows.append(rows_of(f"point_{kind}_ns", [s * 1e9 for s in per], "ns"))

        cols = np.asarray(spec["columns"], dtype=np.int64).reshape(-1, 2)
        ok = [True]

        def column(i):
            x, y = cols[i]
            if not np.array_equal(arr[:, y, x], vol[:, y, x]):
                ok[0] = False

        per = batches(len(cols), column)
        if not ok[0]:
            print("zarr: a column differs from the input", file=sys.stderr)
            return 1
        rows.append(rows_of("column_decode_us", [s * 1e6 for s in per], "us"))
        rows.append(rows_of("column_decode_mvoxel_s", [d / s / 1e6 for s in per], "Mvoxel/s"))
    finally:
        shutil.rmtree(store, ignore_errors=True)
    print(json.dumps({"zarr_version": zarr.__version__, "rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
