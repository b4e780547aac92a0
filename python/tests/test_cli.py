"""Files written from Python open in the `qs` CLI, and files the CLI writes open here."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

import quadstack
from conftest import layered


def run(cli: str, *args: object) -> str:
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 0, f"qs {' '.join(map(str, args))}: {p.stderr}"
    return p.stdout


@pytest.mark.parametrize("dtype", [np.uint8, np.uint32], ids=lambda t: np.dtype(t).name)
def test_python_file_in_cli(tmp_path, cli, dtype):
    a = layered(dtype=dtype, seed=41)
    q = quadstack.from_array(a, attributes=[{"value": int(a.max()), "name": "Top unit", "rgba": (10, 20, 30, 255)}])
    path = tmp_path / "py.qs"
    q.save(path)
    d, h, w = a.shape
    assert f"volume: {w}x{h}x{d} {'u8' if dtype == np.uint8 else 'u32'}" in run(cli, "info", path)
    assert "OK" in run(cli, "validate", path)
    info = json.loads(run(cli, "info", "--json", path))
    assert info["structure"]["nodes"] == q.stats["nodes"] and info["metadata"]["creator"].startswith("quadstack-python")
    pts = [(3, 4, 5), (w - 1, h - 1, d - 1), (10, 7, 2)]
    out = run(cli, "sample", path, *[c for p in pts for c in p]).split("\n")
    assert [int(line.split()[0]) for line in out if line] == [int(a[z, y, x]) for x, y, z in pts]
    col = json.loads(run(cli, "column", "--json", path, 10, 7))
    rec = q.borehole(10, 7, frame=False)[::-1]
    assert [(r["value"], r["bottom"], r["top"]) for r in col["runs"]] == [
        (int(r["unit"]), int(r["bottom"]), int(r["top"])) for r in rec
    ]
    run(cli, "decode", path, tmp_path / "dec.raw")
    raw = np.fromfile(tmp_path / "dec.raw", dtype=dtype).reshape(a.shape)
    np.testing.assert_array_equal(raw, a)


def test_cli_file_in_python(tmp_path, cli):
    a = layered((20, 30, 40), np.uint16, seed=43)
    a.tofile(tmp_path / "v.raw")
    sidecar = {"dims": [40, 30, 20], "type": "u16", "attributes": [{"value": int(a.max()), "name": "Clay", "color": [1, 2, 3, 255]}]}
    (tmp_path / "v.raw.json").write_text(json.dumps(sidecar))
    run(cli, "convert", tmp_path / "v.raw", tmp_path / "v.qs")
    run(cli, "georef", tmp_path / "v.qs", "--epsg", 32631, "--origin", 500000, 5800000, -20, "--spacing", 10, 10, 1)
    q = quadstack.open(tmp_path / "v.qs")
    np.testing.assert_array_equal(q.to_array(), a)
    assert [(x.value, x.name, tuple(x.rgba)) for x in q.attributes] == [(int(a.max()), "Clay", (1, 2, 3, 255))]
    g = q.georef
    assert g.epsg == 32631 and tuple(g.voxel_to_crs[:3, 3]) == (500000, 5800000, -20)
    # The CLI and Python agree on a world-coordinate sample.
    out = run(cli, "sample", tmp_path / "v.qs", "--world", 500125, 5800075, -14.5)
    assert int(out.split()[0]) == int(q.sample([[500125, 5800075, -14.5]], "world")[0])
    # Python's build of the same array gives the same structure as `qs convert`.
    mine = quadstack.from_array(a)
    for k in ("nodes", "intervals", "heightfields", "palette_size"):
        assert mine.stats[k] == q.stats[k], k
