"""Shared fixtures: seeded layered volumes made with numpy, and the `qs` CLI."""

from __future__ import annotations

import os
import sys
import threading
import time
import shutil
from pathlib import Path

import numpy as np
import pytest

import quadstack

DTYPES = [np.uint8, np.uint16, np.uint32]


def layered(shape=(24, 29, 37), dtype=np.uint8, layers=6, seed=1, air=True) -> np.ndarray:
    """A (d, h, w) layered volume: wavy layers of repeated materials with pinch-outs, a
    vertical fault and air (0) above a wavy surface, like tests/test_support.h."""
    d, h, w = shape
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    scale = {np.uint8: 1, np.uint16: 1000, np.uint32: 100_000_000}[np.dtype(dtype).type]
    fault = np.where(x > w * (0.3 + 0.4 * rng.random()) + 0.2 * y, -0.1 * d, 0.0)
    vol = np.zeros(shape, dtype=dtype)
    top = fault.copy()
    k = np.arange(d)[:, None, None]
    fill_value = None
    for _ in range(layers):
        value = int(rng.integers(1, 6)) * scale + (7 if scale > 1000 else 0)
        ax, ay = rng.random() * 3, rng.random() * 3
        fx, fy, ph = 0.05 + rng.random() * 0.3, 0.05 + rng.random() * 0.3, rng.random() * 6.28
        t = d / (layers + 1) * (0.5 + rng.random()) + ax * np.sin(fx * x + ph) + ay * np.cos(fy * y + ph) - ax * 1.5
        t = np.maximum(t, 0)
        below = np.clip(top, 0, d)
        top = top + t
        upper = np.clip(top, 0, d).astype(int)
        mask = (k >= below.astype(int)[None]) & (k < upper[None])
        vol[mask] = value
        fill_value = value
    rest = k >= np.clip(top, 0, d).astype(int)[None]
    vol[rest] = 0 if air else fill_value
    if air:
        surface = (d * (0.75 + 0.1 * np.sin(0.1 * x) * np.cos(0.13 * y))).astype(int)
        vol[k >= surface[None]] = 0
    return vol


@pytest.fixture(scope="session")
def volume() -> np.ndarray:
    return layered()


@pytest.fixture(scope="session")
def big_volume() -> np.ndarray:
    return layered((64, 96, 128), np.uint16, layers=9, seed=3)


@pytest.fixture(scope="session")
def qs_volume(volume):
    return quadstack.from_array(volume, attributes={1: "Sand", 2: "Clay", 3: "Peat", 4: "Gravel", 5: "Silt"})


@pytest.fixture(scope="session")
def cli() -> str:
    """Path of the `qs` CLI: $QS_CLI (set by ctest), else build/bin/qs of this checkout."""
    path = os.environ.get("QS_CLI") or str(Path(__file__).resolve().parents[2] / "build" / "bin" / "qs")
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        if shutil.which("qs"):
            return shutil.which("qs")  # type: ignore[return-value]
        pytest.skip("the qs CLI was not found (set QS_CLI)")
    return path


def iterations_beside(work) -> int:
    """Runs work() in a second thread and counts how often this thread ran pure Python
    while work() was inside its call: about 0 if work() holds the GIL throughout."""
    window: dict[str, float] = {}

    def timed() -> None:
        window["start"] = time.perf_counter()
        work()
        window["end"] = time.perf_counter()

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    try:
        stamps = []
        t = threading.Thread(target=timed)
        t.start()
        while t.is_alive():
            stamps.append(time.perf_counter())  # pure Python: runs only while this thread holds the GIL
        t.join()
    finally:
        sys.setswitchinterval(old)
    s = np.array(stamps)
    return int(((s > window["start"]) & (s < window["end"])).sum())
