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


def test_netcdf_model_of_several_variables(tmp_path, cli):
    """A GeoTOP-like NetCDF model (strat int16 with a fill value, lithok int8, a float
    probability) into one .qs and back: classes equal, the probability within its
    tolerance (stored as codes of step 2T, Scale_Factor/Add_Offset in VARS), the CRS kept."""
    xr = pytest.importorskip("xarray")
    pytest.importorskip("netCDF4")
    rng = np.random.default_rng(8)
    d, h, w = 16, 7, 9
    z = np.arange(d)[:, None, None]
    surface = d - 2 - (np.arange(w)[None, None, :] % 3)
    above = np.broadcast_to(z >= surface, (d, h, w))
    strat = np.where(above, -32768, 1000 + 100 * (z // 5)).astype(np.int16) + np.zeros((d, h, w), np.int16)
    lithok = np.where(above, -127, 1 + (z + np.arange(w)[None, None, :] // 4) % 5).astype(np.int8) + np.zeros((d, h, w), np.int8)
    prob = np.where(above, np.nan, rng.uniform(0, 1, (d, h, w))).astype(np.float32)
    coords = {"z": -10 + 0.5 * (np.arange(d) + 0.5), "y": 480000 + 100 * (np.arange(h) + 0.5),
              "x": 120000 + 100 * (np.arange(w) + 0.5)}
    ds = xr.Dataset(
        {"strat": (("z", "y", "x"), strat), "lithok": (("z", "y", "x"), lithok), "kans": (("z", "y", "x"), prob),
         "crs": xr.DataArray(0, attrs={"epsg_code": 28992})},
        coords=coords,
    )
    for n in ("strat", "lithok", "kans"):
        ds[n].attrs["grid_mapping"] = "crs"
    enc = {"strat": {"_FillValue": -32768}, "lithok": {"_FillValue": -127}, "kans": {"_FillValue": np.nan}}
    src = tmp_path / "model.nc"
    ds.to_netcdf(src, encoding=enc)
    out = tmp_path / "model.qs"
    p = subprocess.run([cli, "convert", str(src), str(out)], capture_output=True, text=True)
    # A float variable without a tolerance is refused, naming it; nothing is written.
    assert p.returncode == 2 and "variable 'kans' holds the non-integral value" in p.stderr
    assert "--attr-tolerance kans=T" in p.stderr and not out.exists()
    assert "3 variables" in run(cli, "convert", src, out, "--attr-tolerance", "kans=0.005")
    variables = {v["name"]: v for v in json.loads(run(cli, "info", out, "--json"))["variables"]}
    assert variables["kans"]["scale_factor"] == 0.01 and variables["kans"]["bytes"] > 0
    back = tmp_path / "back.nc"
    run(cli, "convert", out, back)
    r = xr.open_dataset(back)
    np.testing.assert_array_equal(r.strat.values, ds.strat.where(ds.strat != -32768).values)
    np.testing.assert_array_equal(r.lithok.values, ds.lithok.where(ds.lithok != -127).values)
    got, want = r.kans.values, ds.kans.values
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    assert np.nanmax(np.abs(got - want)) <= 0.005 + 1e-6  # the stated bound (float32 rounding aside)
    assert int(r.crs.attrs["epsg_code"]) == 28992
    q = quadstack.open(out)
    assert q.variables == ("strat", "lithok", "kans") and q["kans"].quantization[1] == 0.01
