"""Several variables on one grid in one .qs file (format 1.1, VARS): open, pick by name,
save, bytes and pickling, to_xarray as a Dataset, from_xarray of a Dataset, the xarray
backend, and the errors."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import quadstack
from conftest import layered

xr = pytest.importorskip("xarray")


def geotop_like() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """strat (uint16, 0 above the surface), lithok (uint8, classes inside the units) and a
    probability in [0, 1] (NaN above the surface), (z, y, x)."""
    strat = layered((20, 9, 12), np.uint16, seed=4)
    z = np.arange(20)[:, None, None]
    x = np.arange(12)[None, None, :]
    lithok = np.where(strat == 0, 0, 1 + (strat.astype(np.int64) * 3 + (z + x // 5) // 3) % 6).astype(np.uint8)
    prob = np.where(strat == 0, np.nan, ((z * 7 + x * 3) % 101) / 100.0)
    return strat, lithok, prob


def dataset() -> xr.Dataset:
    strat, lithok, prob = geotop_like()
    d, h, w = strat.shape
    coords = {"z": -10 + 0.5 * (np.arange(d) + 0.5), "y": 480000 + 100 * (np.arange(h) + 0.5),
              "x": 120000 + 100 * (np.arange(w) + 0.5)}
    crs = xr.DataArray(0, attrs={"epsg_code": 28992})
    ds = xr.Dataset(
        {
            "strat": (("z", "y", "x"), strat, {"grid_mapping": "crs"}),
            "lithok": (("z", "y", "x"), lithok, {"grid_mapping": "crs", "units": "1"}),
            "kans_zand": (("z", "y", "x"), prob, {"grid_mapping": "crs", "units": "1"}),
            "crs": crs,
        },
        coords=coords,
    )
    ds["strat"].encoding["_FillValue"] = 0
    ds["lithok"].encoding["_FillValue"] = 0
    return ds


def test_from_xarray_dataset_writes_one_file(tmp_path):
    strat, lithok, _ = geotop_like()
    q = quadstack.from_xarray(dataset(), vars=["strat", "lithok"])
    assert q.variables == ("strat", "lithok") and q.name == "strat"
    path = tmp_path / "model.qs"
    q.save(path)
    back = quadstack.open(path)
    assert back.variables == ("strat", "lithok")
    np.testing.assert_array_equal(back.to_array(), strat)
    np.testing.assert_array_equal(back["lithok"].to_array(), lithok)
    assert back["lithok"].units == "1" and back["lithok"].dtype == np.uint8
    assert back["lithok"].georef.epsg == 28992  # the georeference is shared
    # Bytes and pickling keep every variable.
    again = quadstack.from_bytes(back.to_bytes())
    assert again.variables == back.variables and again.to_bytes() == back.to_bytes()
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(back["lithok"]))["lithok"].to_array(), lithok)
    # Smaller than two single-variable files.
    single = sum(len(quadstack.from_xarray(dataset(), n).to_bytes()) for n in ("strat", "lithok"))
    assert path.stat().st_size < single


def test_to_xarray_and_backend_give_every_variable(tmp_path):
    strat, lithok, _ = geotop_like()
    path = tmp_path / "model.qs"
    quadstack.from_xarray(dataset(), vars=["strat", "lithok"]).save(path)
    q = quadstack.open(path)
    ds = q.to_xarray()
    assert isinstance(ds, xr.Dataset) and set(ds.data_vars) == {"strat", "lithok"}
    np.testing.assert_array_equal(np.isnan(ds.strat.values), strat == 0)  # masked as the DataArray is
    np.testing.assert_array_equal(ds.lithok.fillna(0).values, lithok)
    opened = xr.open_dataset(path, engine="quadstack")
    assert set(opened.data_vars) == {"strat", "lithok"}
    np.testing.assert_array_equal(opened.lithok[2:5].values, lithok[2:5])
    np.testing.assert_array_equal(opened.strat.values, strat)
    # The single-variable API is unchanged.
    one = quadstack.from_array(strat, nodata=0)
    assert one.variables == () and one.name is None
    assert isinstance(one.to_xarray(), xr.DataArray)


def test_every_3d_variable_and_quantized_floats(tmp_path):
    ds = dataset()
    q = quadstack.from_xarray(ds, quantize={"kans_zand": (0.0, 0.01)})
    assert q.variables == ("strat", "lithok", "kans_zand")
    path = tmp_path / "all.qs"
    q.save(path)
    p = quadstack.open(path)["kans_zand"]
    assert p.quantization == (0.0, 0.01)  # the file's Add_Offset and Scale_Factor
    decoded = p.to_xarray().values
    prob = geotop_like()[2]
    np.testing.assert_array_equal(np.isnan(decoded), np.isnan(prob))
    np.testing.assert_allclose(decoded[~np.isnan(prob)], prob[~np.isnan(prob)], atol=0.005 + 1e-12)


def test_errors():
    q = quadstack.from_xarray(dataset(), vars=["strat", "lithok"])
    with pytest.raises(quadstack.NotFoundError, match="strat, lithok"):
        q["porosity"]
    ds = dataset()
    ds["other"] = (("z2", "y", "x"), np.zeros((3, 9, 12), np.uint8))
    with pytest.raises(quadstack.InvalidArgumentError, match="variable 'other' has dims"):
        quadstack.from_xarray(ds, vars=["strat", "other"])
    with pytest.raises(quadstack.InvalidArgumentError, match="vars= picks variables"):
        quadstack.from_xarray(ds["strat"], vars=["strat"])
    with pytest.raises(quadstack.NotFoundError):
        quadstack.from_array(geotop_like()[0])["strat"]
