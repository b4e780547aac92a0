"""sample() releases the GIL: a second Python thread keeps running while it works."""

from __future__ import annotations

import numpy as np

import quadstack
from conftest import iterations_beside, layered


def test_sample_releases_the_gil():
    a = layered((64, 96, 128), np.uint8, seed=21)
    q = quadstack.from_array(a)
    rng = np.random.default_rng(1)
    n = 1_000_000
    pts = np.ascontiguousarray(
        np.column_stack([rng.integers(0, 128, n), rng.integers(0, 96, n), rng.integers(0, 64, n)]), dtype=np.int64
    )
    result: dict[str, np.ndarray] = {}

    def work() -> None:
        result["values"] = q.sample(pts, threads=1)

    during = iterations_beside(work)
    # With the GIL held for the whole call this thread could not run between start and end.
    assert during > 100, f"{during} iterations of the other thread during sample()"
    np.testing.assert_array_equal(result["values"], a[pts[:, 2], pts[:, 1], pts[:, 0]])
