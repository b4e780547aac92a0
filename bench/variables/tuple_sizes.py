"""Sizes of two variables on one grid, stored three ways (format-spec §15.2, "separate
trees, not a tuple tree"): two single-variable files, one file of two trees (VARS), and
one tree over (strat, lithok) tuples coded as strat * 256 + lithok in one u32 variable.

GeoTOP-like data, seeded: `strat` from `qs gen strata` (smooth unit boundaries, pinch-
outs, a fault), `lithok` classes that change inside the units (beds of 2-6 voxels with
undulating boundaries, 2-3 classes per unit; with --independent one set of beds across
all units), 0 (nodata) where strat is 0. Every file is
built with the defaults of `qs convert` (codec auto, mipmaps). Run from the build folder
with the Python package on the path:

    PYTHONPATH=python python ../bench/variables/tuple_sizes.py bin/qs OUT_DIR [--scale S] [--seed N]

Prints CSV: representation,bytes,bpv,core_bytes.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np

import quadstack


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("qs", help="the qs tool (for `qs gen strata`)")
    ap.add_argument("out")
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--independent", action="store_true",
                    help="lithok beds that ignore the units (one set of classes, boundaries across units)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    raw = os.path.join(a.out, "strat.raw")
    subprocess.run([a.qs, "gen", "strata", raw, "--scale", str(a.scale), "--seed", str(a.seed), "--type", "u16",
                    "--no-progress"], check=True, capture_output=True)
    w, h, d = json.load(open(raw + ".json"))["dims"]
    strat = np.fromfile(raw, dtype=np.uint16).reshape(d, h, w)
    rng = np.random.default_rng(a.seed)
    z = np.arange(d)[:, None, None]
    y = np.arange(h)[None, :, None]
    x = np.arange(w)[None, None, :]
    lithok = np.zeros(strat.shape, np.uint8)
    for u in np.unique(strat) if not a.independent else [None]:
        if u == 0:
            continue
        classes = rng.choice(np.arange(1, 9), size=int(rng.integers(2, 4)), replace=False)
        period = int(rng.integers(2, 7))
        wave = np.sin(x / rng.uniform(8, 30) + y / rng.uniform(8, 30) + rng.uniform(0, 2 * np.pi)) * rng.uniform(0.5, 2.5)
        bed = np.broadcast_to(np.floor((z + wave) / period).astype(np.int64) % len(classes), strat.shape)
        m = strat == u if u is not None else strat != 0
        lithok[m] = classes[bed[m]].astype(np.uint8)
    tuple_code = strat.astype(np.uint32) * 256 + lithok
    qs_strat = quadstack.from_array(strat, nodata=0)
    qs_lithok = quadstack.from_array(lithok, nodata=0)
    qs_tuple = quadstack.from_array(tuple_code, nodata=0)
    two = quadstack._api.combine_variables([("strat", qs_strat), ("lithok", qs_lithok)])
    voxels = strat.size
    rows = [
        ("strat alone", len(qs_strat.to_bytes()), qs_strat.nbytes),
        ("lithok alone", len(qs_lithok.to_bytes()), qs_lithok.nbytes),
        ("two single-variable files", len(qs_strat.to_bytes()) + len(qs_lithok.to_bytes()),
         qs_strat.nbytes + qs_lithok.nbytes),
        ("one file, two trees (VARS)", len(two.to_bytes()), qs_strat.nbytes + qs_lithok.nbytes),
        ("one tuple tree (strat*256+lithok, u32)", len(qs_tuple.to_bytes()), qs_tuple.nbytes),
    ]
    print(f"# {w}x{h}x{d} voxels, {len(np.unique(strat)) - 1} units, {len(np.unique(lithok)) - 1} classes, "
          f"{len(np.unique(tuple_code)) - 1} tuples")
    print("representation,bytes,bpv,core_bytes")
    for name, b, core in rows:
        print(f"{name},{b},{8 * b / voxels:.4f},{core}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
