"""xarray round trips carry coordinates and the CRS (rioxarray / CF attributes)."""

from __future__ import annotations

import numpy as np
import pytest

import quadstack
from conftest import layered

xr = pytest.importorskip("xarray")

WKT = (
    'PROJCS["WGS 84 / UTM zone 31N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],'
    'PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],'
    'PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",3],PARAMETER["scale_factor",0.9996],'
    'PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1],AUTHORITY["EPSG","32631"]]'
)


def test_to_xarray(tmp_path):
    a = layered((12, 10, 14), np.uint8, seed=51)
    g = quadstack.Georeference.from_origin_spacing((1000.0, 2000.0, -30.0), (5.0, 5.0, 0.5), epsg=32631, wkt=WKT)
    q = quadstack.from_array(a, georef=g, attributes={1: "Fine sand", 2: "Clay"}, nodata=0)
    da = q.to_xarray(mask_nodata=False)  # the stored integers (CF-encoded)
    assert da.dims == ("z", "y", "x") and da.dtype == np.uint8
    np.testing.assert_array_equal(da.values, a)
    np.testing.assert_allclose(da.x.values, 1000 + 5 * (np.arange(14) + 0.5))
    np.testing.assert_allclose(da.z.values, -30 + 0.5 * (np.arange(12) + 0.5))
    assert da.z.attrs["positive"] == "up"
    assert da.attrs["grid_mapping"] == "spatial_ref" and da.attrs["epsg"] == 32631
    assert da.spatial_ref.attrs["crs_wkt"] == WKT and da.spatial_ref.attrs["spatial_ref"] == WKT
    assert da.spatial_ref.attrs["GeoTransform"].split() == ["1000.0", "5.0", "0.0", "2000.0", "0.0", "5.0"]
    assert list(da.attrs["flag_values"]) == [1, 2] and da.attrs["flag_meanings"] == "Fine_sand Clay"
    assert da.attrs["_FillValue"] == 0

    back = quadstack.from_xarray(da)
    np.testing.assert_array_equal(back.to_array(), a)
    assert back.georef == g
    assert [(x.value, x.name) for x in back.attributes] == [(1, "Fine_sand"), (2, "Clay")]
    assert back.nodata == 0

    # By default nodata is NaN (CF-decoded) and the encoding writes the integers back.
    masked = q.to_xarray()
    assert masked.dtype.kind == "f" and "_FillValue" not in masked.attrs
    assert masked.encoding == {"dtype": np.dtype(np.uint8), "_FillValue": 0}
    np.testing.assert_array_equal(np.isnan(masked.values), a == 0)
    np.testing.assert_array_equal(quadstack.from_xarray(masked).to_array(), a)


def test_from_xarray_north_up_depth():
    # A raster-style cube: y decreasing (north up), depth increasing downwards, dims in
    # another order.
    a = layered((8, 9, 10), np.uint16, seed=52)  # (z up, y, x)
    depth = 100.0 - (np.arange(8) + 0.5) * 2.0  # depth of each k centre: k grows upwards
    da = xr.DataArray(
        a[::-1, ::-1].transpose(2, 1, 0),  # (x, y, depth) with depth increasing, y decreasing
        dims=("easting", "northing", "depth"),
        coords={
            "easting": 300.0 + 4 * (np.arange(10) + 0.5),
            "northing": 900.0 - 4 * (np.arange(9) + 0.5),
            "depth": depth[::-1],
        },
        attrs={"crs": "EPSG:28992"},
    )
    q = quadstack.from_xarray(da)
    g = q.georef
    assert g.epsg == 28992 and g.vertical == "down"
    assert q.shape == (8, 9, 10)
    # The volume is stored with k up: the deepest layer first.
    np.testing.assert_array_equal(q.to_array(), a[:, ::-1])
    # World samples hit the same cells as the DataArray's own coordinates.
    pts = np.array([[300 + 4 * 2.5, 900 - 4 * 3.5, depth[5]], [300 + 4 * 9.5, 900 - 4 * 0.5, depth[0]]])
    want = [int(da.sel(easting=p[0], northing=p[1], depth=p[2], method="nearest")) for p in pts]
    np.testing.assert_array_equal(q.sample(pts, "world"), want)


def test_from_xarray_errors():
    with pytest.raises(quadstack.InvalidArgumentError, match="cannot tell"):
        quadstack.from_xarray(xr.DataArray(np.zeros((2, 3, 4), np.uint8), dims=("a", "b", "c")))
    da = xr.DataArray(np.zeros((2, 3, 4), np.uint8), dims=("a", "b", "c"))
    assert quadstack.from_xarray(da, dims=("a", "b", "c")).shape == (2, 3, 4)
    uneven = xr.DataArray(np.zeros((2, 3, 4), np.uint8), dims=("z", "y", "x"), coords={"x": [0, 1, 3, 4]})
    with pytest.raises(quadstack.InvalidArgumentError, match="not evenly spaced"):
        quadstack.from_xarray(uneven)
    with pytest.raises(quadstack.DtypeError, match="non-integral"):
        quadstack.from_xarray(xr.DataArray(np.full((2, 3, 4), 0.5), dims=("z", "y", "x")))
    # Floats holding whole numbers are class values (as xr.open_dataset decodes them).
    assert quadstack.from_xarray(xr.DataArray(np.zeros((2, 3, 4)), dims=("z", "y", "x"))).dtype == np.uint8


def test_quantized_to_xarray():
    f = np.linspace(2.0, 3.0, 2 * 3 * 4).reshape(2, 3, 4)
    q = quadstack.from_array(f, quantize=(2.0, 0.01))
    da = q.to_xarray(mask_nodata=False)
    assert da.attrs["scale_factor"] == 0.01 and da.attrs["add_offset"] == 2.0
    np.testing.assert_allclose(xr.decode_cf(da.to_dataset()).quadstack.values, f, atol=0.005 + 1e-12)
    decoded = q.to_xarray()  # scaled as xr.open_dataset decodes packed data
    np.testing.assert_allclose(decoded.values, f, atol=0.005 + 1e-12)
    assert decoded.encoding["scale_factor"] == 0.01 and decoded.encoding["add_offset"] == 2.0
    np.testing.assert_array_equal(quadstack.from_xarray(decoded).to_array(), q.to_array())
