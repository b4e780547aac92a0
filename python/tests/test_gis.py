"""GIS interoperability: the CRS as WKT through PROJ in NetCDF exports, xarray (rioxarray)
and beside meshes; GeoTOP-like NetCDF (as xr.open_dataset returns it) into from_xarray."""

from __future__ import annotations

import json
import shutil
import subprocess
import warnings

import numpy as np
import pytest

import quadstack

xr = pytest.importorskip("xarray")

NX, NY, NZ = 7, 5, 6
X0, Y0, Z0 = 120000.0, 480000.0, -10.0  # corner of the first cell (RD New metres, NAP)


def run(cli: str, *args: object) -> str:
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 0, f"qs {' '.join(map(str, args))}: {p.stderr}"
    return p.stdout


def strat_values() -> np.ndarray:
    """(z, y, x) int16 classes with -127 (the fill) above a stepped surface, z up."""
    k, y, x = np.meshgrid(np.arange(NZ), np.arange(NY), np.arange(NX), indexing="ij")
    v = (1000 + 100 * (k // 2)).astype(np.int16)
    v[k >= NZ - 1 - (x + y) % 3] = -127
    return v


def write_geotop(path, *, epsg_as_double=True) -> np.ndarray:
    """A GeoTOP-like NetCDF: dims (z, y, x), 100 m x 100 m x 0.5 m cells in EPSG:28992, y
    north to south, `strat` int16 with _FillValue and flags, a `crs` grid mapping holding
    only epsg_code, and global attributes. Returns the values in (z up, y up, x) order."""
    nc4 = pytest.importorskip("netCDF4")
    v = strat_values()
    with nc4.Dataset(path, "w") as ds:
        ds.title = "GeoTOP-like test tile"
        ds.Conventions = "CF-1.6"
        ds.institution = "test"
        ds.createDimension("z", NZ)
        ds.createDimension("y", NY)
        ds.createDimension("x", NX)
        x = ds.createVariable("x", "f8", ("x",))
        x[:] = X0 + (np.arange(NX) + 0.5) * 100
        x.standard_name = "projection_x_coordinate"
        x.units = "m"
        y = ds.createVariable("y", "f8", ("y",))
        y[:] = (Y0 + (np.arange(NY) + 0.5) * 100)[::-1]
        y.standard_name = "projection_y_coordinate"
        y.units = "m"
        z = ds.createVariable("z", "f8", ("z",))
        z[:] = Z0 + (np.arange(NZ) + 0.5) * 0.5
        z.units = "m"
        z.positive = "up"
        crs = ds.createVariable("crs", "i4", ())
        crs.epsg_code = 28992.0 if epsg_as_double else np.int32(28992)
        s = ds.createVariable("strat", "i2", ("z", "y", "x"), fill_value=np.int16(-127))
        s.set_auto_maskandscale(False)
        s[:] = v[:, ::-1, :]
        s.grid_mapping = "crs"
        s.flag_values = np.array([1000, 1100, 1200], np.int16)
        s.flag_meanings = "HLc BXz KRz"
    return v


def gdal_srs(target: str) -> str:
    if not shutil.which("gdalinfo"):
        pytest.skip("gdalinfo (gdal-bin) is not installed")
    p = subprocess.run(["gdalinfo", target], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_geotop_netcdf_through_qs_keeps_the_crs_and_global_attributes(tmp_path, cli):
    src, qs_path, back = tmp_path / "geotop.nc", tmp_path / "geotop.qs", tmp_path / "back.nc"
    v = write_geotop(src)
    run(cli, "convert", src, qs_path)
    run(cli, "convert", qs_path, back)
    info = gdal_srs(f'NETCDF:"{back}":strat')
    assert 'PROJCRS["Amersfoort / RD New"' in info and 'ID["EPSG",28992]' in info
    with xr.open_dataset(back, decode_coords="all") as ds:
        assert ds.attrs["title"] == "GeoTOP-like test tile" and ds.attrs["Conventions"] == "CF-1.6"
        assert ds.attrs["institution"] == "test"
        crs = ds["crs"] if "crs" in ds.variables else ds.coords["crs"]
        assert crs.attrs["grid_mapping_name"] == "oblique_stereographic"
        assert crs.attrs["epsg_code"] == 28992 and np.asarray(crs.attrs["epsg_code"]).dtype.kind == "i"
        assert crs.attrs["crs_wkt"] == crs.attrs["spatial_ref"]
        pytest.importorskip("rioxarray")
        assert ds["strat"].rio.crs.to_epsg() == 28992
    # Voxel for voxel through .qs and back (fill -127 returned where it was).
    with xr.open_dataset(back, mask_and_scale=False) as ds:
        np.testing.assert_array_equal(ds["strat"].values[:, ::-1, :], v)


def test_python_file_exported_to_netcdf_has_a_crs(tmp_path, cli):
    q = quadstack.from_array(
        np.maximum(strat_values(), 0).astype(np.uint16),
        georef={"origin": (X0, Y0, Z0), "spacing": (100, 100, 0.5), "epsg": 28992},
    )
    q.save(tmp_path / "py.qs")
    run(cli, "convert", tmp_path / "py.qs", tmp_path / "py.nc")
    info = gdal_srs(f'NETCDF:"{tmp_path / "py.nc"}":class')
    assert "Amersfoort / RD New" in info and 'ID["EPSG",28992]' in info


def test_to_xarray_crs_reaches_rioxarray_and_geotiff(tmp_path):
    rioxarray = pytest.importorskip("rioxarray")  # noqa: F841
    q = quadstack.from_array(
        np.maximum(strat_values(), 0).astype(np.uint16),
        georef={"origin": (X0, Y0, Z0), "spacing": (100, 100, 0.5), "epsg": 28992},
        nodata=0,
    )
    da = q.to_xarray()
    assert da.spatial_ref.attrs["grid_mapping_name"] == "oblique_stereographic"
    assert "Amersfoort / RD New" in da.spatial_ref.attrs["crs_wkt"]
    assert da.rio.crs.to_epsg() == 28992
    tif = tmp_path / "top.tif"
    da.isel(z=0).rio.to_raster(tif)
    info = gdal_srs(str(tif))
    assert "Amersfoort / RD New" in info and 'ID["EPSG",28992]' in info
    # And through a NetCDF file written by xarray.
    pytest.importorskip("netCDF4")
    da.to_netcdf(tmp_path / "xr.nc")
    with xr.open_dataset(tmp_path / "xr.nc", decode_coords="all") as ds:
        assert ds[da.name].rio.crs.to_epsg() == 28992


def test_mesh_gets_a_prj_that_proj_reads(tmp_path, cli):
    q = quadstack.from_array(
        np.maximum(strat_values(), 0).astype(np.uint16),
        georef={"origin": (X0, Y0, Z0), "spacing": (100, 100, 0.5), "epsg": 28992},
        attributes={1000: "HLc"},
    )
    q.save(tmp_path / "m.qs")
    out = run(cli, "mesh", tmp_path / "m.qs", "--attr", "HLc", "-o", tmp_path / "hlc.obj")
    assert f"wrote {tmp_path / 'hlc.prj'}" in out
    wkt = (tmp_path / "hlc.prj").read_text()
    pyproj = pytest.importorskip("pyproj")
    crs = pyproj.CRS.from_wkt(wkt)
    assert crs.to_epsg() == 28992 or crs.equals(pyproj.CRS.from_epsg(28992), ignore_axis_order=True)


# --- from_xarray on what xr.open_dataset returns ------------------------------------


def test_from_xarray_takes_cf_decoded_floats_with_nan(tmp_path):
    v = write_geotop(tmp_path / "g.nc")
    with xr.open_dataset(tmp_path / "g.nc") as ds:
        assert ds["strat"].dtype == np.float32 and np.isnan(ds["strat"].values).any()
        q = quadstack.from_xarray(ds, "strat")
    assert q.dtype == np.uint16 and q.nodata == 65535  # the fill -127 cannot be a class value
    # In the file's order (y north to south: the georeference's y spacing is negative).
    want = np.where(v < 0, 65535, v.astype(np.int64)).astype(np.uint16)[:, ::-1, :]
    np.testing.assert_array_equal(q.to_array(), want)
    assert q.georef.epsg == 28992
    assert [(a.value, a.name) for a in q.attributes] == [(1000, "HLc"), (1100, "BXz"), (1200, "KRz")]
    np.testing.assert_allclose(q.georef.voxel_to_world(np.array([[0.0, 5.0, 0.0]]))[0], [X0, Y0, Z0])
    assert q.sample([[X0 + 150, Y0 + 250, Z0 + 0.2]], "world").tolist() == [int(v[0, 2, 1])]


def test_from_xarray_takes_signed_integers_and_the_only_3d_variable(tmp_path):
    v = write_geotop(tmp_path / "g.nc")
    with xr.open_dataset(tmp_path / "g.nc", mask_and_scale=False) as ds:
        assert ds["strat"].dtype == np.int16
        q = quadstack.from_xarray(ds)  # strat is the only 3D variable
    np.testing.assert_array_equal(q.to_array(), np.where(v < 0, 65535, v.astype(np.int64))[:, ::-1, :])
    assert q.dtype == np.uint16 and q.georef.epsg == 28992
    small = xr.DataArray(np.array([[[1, 2], [3, -1]]], np.int64), dims=("z", "y", "x"), attrs={"_FillValue": -1})
    q8 = quadstack.from_xarray(small)
    assert q8.dtype == np.uint8 and q8.nodata == 255 and q8.to_array().tolist() == [[[1, 2], [3, 255]]]


def test_from_xarray_errors_name_the_problem():
    with pytest.raises(quadstack.DtypeError, match="negative class values"):
        quadstack.from_xarray(xr.DataArray(np.full((2, 2, 2), -3, np.int16), dims=("z", "y", "x")))
    with pytest.raises(quadstack.DtypeError, match="non-integral value 2.5"):
        quadstack.from_xarray(xr.DataArray(np.full((2, 2, 2), 2.5), dims=("z", "y", "x")))
    with pytest.raises(quadstack.DtypeError, match="above the uint32 maximum"):
        quadstack.from_xarray(xr.DataArray(np.full((2, 2, 2), 2**40, np.int64), dims=("z", "y", "x")))
    ds = xr.Dataset({n: (("z", "y", "x"), np.zeros((2, 2, 2), np.uint8)) for n in ("a", "b")})
    # A Dataset of several 3D variables gives all of them (one file of several variables).
    assert quadstack.from_xarray(ds).variables == ("a", "b")
    with pytest.raises(quadstack.InvalidArgumentError, match="variable 'c' not in the Dataset"):
        quadstack.from_xarray(ds, vars=["a", "c"])
    with pytest.raises(quadstack.InvalidArgumentError, match="variable 'c' not in the Dataset"):
        quadstack.from_xarray(ds, "c")
    assert quadstack.from_xarray(ds, "b").shape == (2, 2, 2)
    with pytest.raises(quadstack.InvalidArgumentError, match="DataArray or Dataset"):
        quadstack.from_xarray(np.zeros((2, 2, 2), np.uint8))


def test_from_xarray_warns_when_no_crs_is_found():
    da = xr.DataArray(
        np.ones((2, 3, 4), np.uint8), dims=("z", "y", "x"), coords={"x": np.arange(4) * 10.0, "y": np.arange(3) * 10.0}
    )
    with pytest.warns(UserWarning, match="no CRS"):
        q = quadstack.from_xarray(da)
    assert q.georef.epsg == 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        quadstack.from_xarray(da.assign_attrs(crs="EPSG:28992"))


def test_from_xarray_finds_rio_crs():
    pytest.importorskip("rioxarray")
    da = xr.DataArray(
        np.ones((2, 3, 4), np.uint8), dims=("z", "y", "x"), coords={"x": np.arange(4) * 10.0, "y": np.arange(3) * 10.0}
    ).rio.write_crs("EPSG:28992", grid_mapping_name="my_crs")
    assert quadstack.from_xarray(da).georef.epsg == 28992


# --- to_xarray: the variable's name and nodata ----------------------------------------


def test_to_xarray_keeps_the_name_and_masks_nodata(tmp_path, cli):
    write_geotop(tmp_path / "g.nc")
    run(cli, "convert", tmp_path / "g.nc", tmp_path / "g.qs")
    q = quadstack.open(tmp_path / "g.qs")
    da = q.to_xarray()
    assert da.name == "strat"
    assert np.isnan(da.values).sum() == int((q.to_array() == q.nodata).sum()) > 0
    assert da.encoding["_FillValue"] == q.nodata and da.encoding["dtype"] == q.dtype
    raw = q.to_xarray(mask_nodata=False)
    assert raw.dtype == q.dtype and raw.attrs["_FillValue"] == q.nodata
    # xarray's own round trip: integers on disk, NaN again when read.
    pytest.importorskip("netCDF4")
    da.to_netcdf(tmp_path / "rt.nc")
    with xr.open_dataset(tmp_path / "rt.nc") as ds:
        np.testing.assert_array_equal(np.isnan(ds["strat"].values), np.isnan(da.values))
    with xr.open_dataset(tmp_path / "rt.nc", mask_and_scale=False) as ds:
        assert ds["strat"].dtype == q.dtype
        np.testing.assert_array_equal(ds["strat"].values, q.to_array())
    # And back into a QuadStack: the same voxels, nodata and name.
    back = quadstack.from_xarray(da)
    np.testing.assert_array_equal(back.to_array(), q.to_array())
    assert back.nodata == q.nodata and back.to_xarray().name == "strat"
    assert json.loads(json.dumps(back.metadata))["source"]["variable"] == "strat"


# --- --json on every command a script parses, and the CRS in qs info -----------------


def georef_file(tmp_path):
    q = quadstack.from_array(
        np.maximum(strat_values(), 0).astype(np.uint16),
        georef={"origin": (X0, Y0, Z0), "spacing": (100, 100, 0.5), "epsg": 28992, "vertical_datum": "NAP"},
        attributes={1000: "HLc", 1100: "BXz", 1200: "KRz"},
        nodata=0,
    )
    q.save(tmp_path / "g.qs")
    return tmp_path / "g.qs"


def run_json(cli, *args):
    return json.loads(run(cli, *args, "--json"))


def test_info_shows_crs_extent_and_units(tmp_path, cli):
    path = georef_file(tmp_path)
    text = run(cli, "info", path)
    assert "crs: EPSG:28992, Amersfoort / RD New" in text
    assert "extent: x 120000.000 .. 120700.000, y 480000.000 .. 480500.000, z -10.000 .. -7.000 metre" in text
    assert "1000 HLc, 1100 BXz, 1200 KRz" in text
    j = run_json(cli, "info", path)
    assert j["crs"]["epsg"] == 28992 and j["crs"]["name"] == "Amersfoort / RD New"
    assert 'AUTHORITY["EPSG","28992"]' in j["crs"]["wkt"]
    assert j["extent"]["x"] == [120000.0, 120700.0] and j["extent"]["z"] == [-10.0, -7.0]
    assert j["extent"]["vertical_datum"] == "NAP"
    assert j["units"] == [{"value": 1000, "name": "HLc"}, {"value": 1100, "name": "BXz"}, {"value": 1200, "name": "KRz"}]
    q = quadstack.from_array(np.ones((2, 2, 2), np.uint8))
    q.save(tmp_path / "plain.qs")
    assert "crs: no georeference" in run(cli, "info", tmp_path / "plain.qs")
    assert run_json(cli, "info", tmp_path / "plain.qs")["crs"] is None


def test_json_on_georef_sample_validate_surface_mesh_convert_gen(tmp_path, cli):
    path = georef_file(tmp_path)
    g = run_json(cli, "georef", path)
    assert g["crs"]["epsg"] == 28992 and g["spacing"] == [100.0, 100.0, 0.5] and g["origin"] == [X0, Y0, Z0]
    assert abs(g["corner_lonlat"][0] - 4.88) < 0.05 and abs(g["corner_lonlat"][1] - 52.31) < 0.05
    s = run_json(cli, "sample", path, 1, 2, 0, 0, 0, NZ - 1)
    assert [(p["voxel"], p["value"], p["name"]) for p in s[:1]] == [([1, 2, 0], 1000, "HLc")]
    assert s[1]["nodata"] is True and s[1]["value"] == 0
    w = run_json(cli, "sample", path, "--world", X0 + 150, Y0 + 250, Z0 + 0.2)
    assert w[0]["voxel"] == [1, 2, 0] and w[0]["world"] == [X0 + 150, Y0 + 250, Z0 + 0.2]
    assert run_json(cli, "validate", path) == {"file": str(path), "valid": True, "error": None}
    bad = tmp_path / "bad.qs"
    bad.write_bytes(b"QSTK" + b"\0" * 60)
    p = subprocess.run([cli, "validate", bad, "--json"], capture_output=True, text=True)
    assert p.returncode == 1 and json.loads(p.stdout)["valid"] is False
    sj = run_json(cli, "surface", path, "--attr", "HLc", "-o", tmp_path / "top.tif")
    assert sj["unit"] == {"value": 1000, "name": "HLc"} and sj["columns"] == [NX, NY] and sj["crs"]["epsg"] == 28992
    mj = run_json(cli, "mesh", path, "--attr", "HLc", "-o", tmp_path / "top.ply")
    assert mj["prj"] == str(tmp_path / "top.prj") and mj["triangles"] > 0
    cj = run_json(cli, "convert", path, tmp_path / "g.nc")
    assert cj["format"] == "netcdf" and cj["dims"] == [NX, NY, NZ] and cj["bytes"] > 0
    cq = run_json(cli, "convert", tmp_path / "g.nc", tmp_path / "back.qs")
    assert cq["format"] == "qs" and cq["crs"]["epsg"] == 28992 and cq["type"] == "u16"
    nc_info = run_json(cli, "info", tmp_path / "g.nc")
    assert nc_info["format"] == "netcdf" and nc_info["dims"] == [NX, NY, NZ] and nc_info["nodata"] == 0
    dj = run_json(cli, "decode", path, tmp_path / "g.raw")
    assert dj["bytes"] == NX * NY * NZ * 2 and dj["sidecar"] == str(tmp_path / "g.raw") + ".json"
    fams = run_json(cli, "gen", "--list")
    assert any(f["name"] == "terrain1" and f["dims"] == [1024, 512, 250] for f in fams)


def test_python_queries_name_world_coordinates(tmp_path):
    q = quadstack.open(georef_file(tmp_path))
    with pytest.raises(quadstack.OutOfRangeError, match="coords='world'.*x 120000 .. 120700"):
        q.borehole(X0 + 150, Y0 + 250)
    with pytest.raises(quadstack.OutOfRangeError, match="coords='world'"):
        q.sample([[X0 + 150, Y0 + 250, Z0 + 0.2]])
    assert q.sample([[X0 + 150, Y0 + 250, Z0 + 0.2]], "world").tolist() == [1000]
    assert q.borehole(X0 + 150, Y0 + 250, "world", frame=False)["name"][-1] == "HLc"
    plain = quadstack.from_array(np.ones((2, 2, 2), np.uint8))
    with pytest.raises(quadstack.OutOfRangeError) as e:
        plain.borehole(5, 5)
    assert "world" not in str(e.value)


# --- borehole --points: CSV as spreadsheets write it; nodata runs named -------------


@pytest.mark.parametrize(
    "text",
    [
        'id,X,Y\n"A","120150","480250"\n',
        "Name;Easting;Northing\nA;120150,0;480250,0\n",  # ';' with decimal commas
        "ID\tx\ty\nA\t120150\t480250\n",
        '"id","x","y"\n"A", 120150 ,480250\n',
    ],
    ids=["quoted", "semicolon", "tab", "quoted_header"],
)
def test_borehole_points_csv_dialects(tmp_path, cli, text):
    path = georef_file(tmp_path)
    pts = tmp_path / "pts.csv"
    pts.write_text(text)
    j = run_json(cli, "borehole", path, "--points", pts)
    (b,) = j["boreholes"]
    assert b["id"] == "A" and b["x"] == 120150.0 and b["y"] == 480250.0 and b["column"] == [1, 2]
    assert b["intervals"][-1]["name"] == "HLc"


def test_borehole_points_csv_errors_name_line_and_cell(tmp_path, cli):
    path = georef_file(tmp_path)
    pts = tmp_path / "bad.csv"
    pts.write_text("x,y\n120150,480250\n120150,north\n")
    p = subprocess.run([cli, "borehole", path, "--points", pts], capture_output=True, text=True)
    assert p.returncode == 2 and f"points file '{pts}' line 3: 'north' in column 'y' is not a number" in p.stderr
    pts.write_text("a,b\n1,2\n")
    p = subprocess.run([cli, "borehole", path, "--points", pts], capture_output=True, text=True)
    assert p.returncode == 2 and "needs a header with columns x,y (CRS) or lon,lat (degrees); it has: a, b" in p.stderr


def test_borehole_names_nodata_runs(tmp_path, cli):
    path = georef_file(tmp_path)  # nodata 0 above a stepped surface
    j = run_json(cli, "borehole", path, "--world", X0 + 150, Y0 + 250)
    top = j["intervals"][0]
    assert top["value"] == 0 and top["name"] == "nodata" and top["nodata"] is True
    assert j["intervals"][1]["nodata"] is False
    csv = run(cli, "borehole", path, "--world", X0 + 150, Y0 + 250, "--csv").splitlines()
    assert csv[1].split(",")[3:5] == ["0", "nodata"]
    q = quadstack.open(path)
    assert q.borehole(X0 + 150, Y0 + 250, "world", frame=False)["name"][0] == "nodata"
