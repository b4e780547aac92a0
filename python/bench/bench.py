"""Python vs C++ on the same data: QuadStack.sample throughput and from_array vs `qs convert`.

    python bench.py --cli build/bin/qs --timing build/bin/qs_sample_timing [--scale 1] [--points 1000000]

Generates the `strata` family with `qs gen` (the project's default volume, 256x256x128 at
scale 1) as raw + sidecar, then
  1. times `qs convert RAW OUT.qs` (read, build, mipmaps, atomic write) against
     quadstack.from_array on the same array (build + mipmaps) and from_array + save;
  2. samples the same 10^6 random in-volume points with QuadStack.sample (one thread and
     all cores; int64 (N, 3) input, the no-conversion path) and with qs_sample_timing
     (python/bench/sample_timing.cpp: the same loop in C++).
Reports medians over --repeats runs (default 7), and the Python/C++ ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import timeit
from pathlib import Path

import numpy as np

import quadstack


def median_seconds(fn, repeats: int) -> float:
    return statistics.median(timeit.repeat(fn, number=1, repeat=repeats))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", required=True)
    ap.add_argument("--timing", required=True)
    ap.add_argument("--scale", type=int, default=1)
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        raw = t / "strata.raw"
        subprocess.run([args.cli, "gen", "strata", str(raw), "--scale", str(args.scale)], check=True, capture_output=True)
        side = json.loads(Path(str(raw) + ".json").read_text())
        w, h, d = side["dims"]
        a = np.fromfile(raw, dtype={"u8": np.uint8, "u16": np.uint16, "u32": np.uint32}[side["type"]]).reshape(d, h, w)
        voxels = a.size
        print(f"volume: strata scale {args.scale}, {w}x{h}x{d} {a.dtype} ({voxels / 1e6:.1f} M voxels), {os.cpu_count()} cores")

        env = {**os.environ, "SOURCE_DATE_EPOCH": "0"}
        convert = median_seconds(
            lambda: subprocess.run([args.cli, "convert", str(raw), str(t / "cli.qs")], check=True, capture_output=True, env=env),
            args.repeats,
        )
        startup = median_seconds(lambda: subprocess.run([args.cli, "--version"], check=True, capture_output=True), args.repeats)
        verbose = subprocess.run([args.cli, "convert", "-v", str(raw), str(t / "cli.qs")], check=True, capture_output=True,
                                 text=True, env=env).stdout
        cli_build = float(re.search(r"time: ([\d.]+) s total", verbose).group(1))
        build = median_seconds(lambda: quadstack.from_array(a), args.repeats)
        build_save = median_seconds(lambda: quadstack.from_array(a).save(t / "py.qs"), args.repeats)
        print(f"qs convert (read raw, build, mipmaps, write): {convert * 1e3:8.1f} ms  {voxels / convert / 1e6:7.1f} M voxels/s")
        print(f"  of which process start (qs --version):       {startup * 1e3:8.1f} ms; build as qs convert -v reports it "
              f"(SBR to encode, no mipmaps): {cli_build * 1e3:.1f} ms")
        print(f"from_array (build, mipmaps):                  {build * 1e3:8.1f} ms  {voxels / build / 1e6:7.1f} M voxels/s")
        print(f"from_array + save:                            {build_save * 1e3:8.1f} ms  {voxels / build_save / 1e6:7.1f} M voxels/s")
        print(f"ratio from_array+save / qs convert: {build_save / convert:.3f}")

        q = quadstack.open(t / "cli.qs")
        rng = np.random.default_rng(7)
        n = args.points
        pts = np.ascontiguousarray(np.column_stack([rng.integers(0, w, n), rng.integers(0, h, n), rng.integers(0, d, n)]), dtype=np.int64)
        pts.tofile(t / "points.i64")
        cpp = subprocess.run([args.timing, str(t / "cli.qs"), str(t / "points.i64"), str(args.repeats)], check=True,
                             capture_output=True, text=True).stdout
        cpp_ns = {int(m.group(1)): float(m.group(2)) for m in re.finditer(r"threads=(\d+) .*ns_per_point=([\d.]+)", cpp)}
        np.testing.assert_array_equal(q.sample(pts), a[pts[:, 2], pts[:, 1], pts[:, 0]])
        for threads in (1, 0):
            s = median_seconds(lambda: q.sample(pts, threads=threads), args.repeats)
            nthreads = 1 if threads == 1 else os.cpu_count()
            ns = s * 1e9 / n
            c = cpp_ns.get(nthreads, float("nan"))
            print(f"sample {n} points, {nthreads} thread(s): python {ns:6.1f} ns/point ({n / s / 1e6:5.2f} M points/s), "
                  f"C++ {c:6.1f} ns/point; ratio python/C++ {ns / c:.3f}")
        fl = pts.astype(np.float64) + 0.5
        s = median_seconds(lambda: q.sample(fl), args.repeats)
        print(f"sample {n} float voxel points (floor in numpy), all threads: {s * 1e9 / n:6.1f} ns/point")
        g = quadstack.Georeference.from_origin_spacing((500_000.0, 5_800_000.0, -100.0), (10.0, 10.0, 1.0), epsg=32631)
        q.georef = g
        world = g.voxel_to_world(fl)
        s = median_seconds(lambda: q.sample(world, "world"), args.repeats)
        print(f"sample {n} world points, all threads: {s * 1e9 / n:6.1f} ns/point")
        lonlat = q.world_to_lonlat(world)
        s = median_seconds(lambda: q.sample(lonlat, "lonlat"), max(1, args.repeats // 2))
        print(f"sample {n} lon/lat points (UTM via GeographicLib), all threads: {s * 1e9 / n:6.1f} ns/point")
    return 0


if __name__ == "__main__":
    sys.exit(main())
