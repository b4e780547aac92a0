"""Georeference: round trips, world and lon/lat queries, surfaces with a geotransform."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import quadstack
from conftest import layered


@pytest.fixture(scope="module")
def utm():
    a = layered((24, 29, 37), np.uint8, seed=31)
    g = quadstack.Georeference.from_origin_spacing(
        (500_000.0, 5_800_000.0, -40.0), (25.0, 25.0, 2.0), epsg=32631, vertical_datum="EGM96"
    )
    return quadstack.from_array(a, georef=g, attributes={1: "Sand", 2: "Clay"}), a, g


def test_georef_round_trip(tmp_path, utm):
    q, a, g = utm
    assert q.georef == g and q.georef is not g
    path = tmp_path / "g.qs"
    q.save(path)
    r = quadstack.open(path)
    assert r.georef == g
    np.testing.assert_array_equal(r.georef.voxel_to_crs, g.voxel_to_crs)
    assert (r.georef.epsg, r.georef.vertical, r.georef.vertical_datum, r.georef.linear_unit) == (32631, "up", "EGM96", "metre")
    assert pickle.loads(pickle.dumps(g)) == g
    assert g != "EPSG:32631" and not (q.attributes[0] == 1)
    r.georef = None
    assert r.georef is None


def test_georef_forms():
    m = np.eye(4)
    m[0, 0], m[1, 1], m[2, 2], m[0, 3] = 10, 10, 0.5, 1000
    a = quadstack.Georeference(m, epsg=28992, vertical="down", vertical_datum="NAP")
    b = quadstack.Georeference.from_origin_spacing((1000, 0, 0), (10, 10, 0.5), epsg=28992, vertical="down")
    assert a.vertical == "down" and b.vertical == "down"
    np.testing.assert_array_equal(a.voxel_to_crs[:2], b.voxel_to_crs[:2])
    assert b.voxel_to_crs[2, 2] == -0.5  # depth grows downwards while k grows upwards
    q = quadstack.from_array(np.ones((2, 3, 4), np.uint8), georef={"origin": (1000, 0, 0), "spacing": (10, 10, 0.5), "epsg": 28992})
    assert q.georef.epsg == 28992 and q.georef.voxel_to_crs[0, 3] == 1000
    q.georef = {"voxel_to_crs": m.tolist(), "wkt": 'LOCAL_CS["x"]', "linear_unit": "foot"}
    assert q.georef.wkt == 'LOCAL_CS["x"]' and q.georef.linear_unit == "foot"
    with pytest.raises(quadstack.InvalidArgumentError, match="unknown georef keys"):
        q.georef = {"origin": (0, 0, 0), "spacing": (1, 1, 1), "crs": 4326}
    with pytest.raises(quadstack.InvalidArgumentError, match="singular"):
        q.georef = {"voxel_to_crs": np.diag([1.0, 0.0, 1.0, 1.0])}
    with pytest.raises(quadstack.InvalidArgumentError, match="last row"):
        quadstack.Georeference(np.ones((4, 4)))
    with pytest.raises(quadstack.InvalidArgumentError, match="vertical"):
        quadstack.Georeference(vertical="sideways")


def test_sample_world_and_lonlat(utm):
    q, a, g = utm
    d, h, w = a.shape
    rng = np.random.default_rng(5)
    n = 20_000
    vox = np.column_stack([rng.integers(0, w, n), rng.integers(0, h, n), rng.integers(0, d, n)])
    centres = vox + 0.5
    world = g.voxel_to_world(centres)
    np.testing.assert_allclose(g.world_to_voxel(world), centres, atol=1e-9)
    want = a[vox[:, 2], vox[:, 1], vox[:, 0]]
    np.testing.assert_array_equal(q.sample(world, "world"), want)
    lonlat = q.world_to_lonlat(world)
    assert np.all((lonlat[:, 0] > 0) & (lonlat[:, 0] < 6) & (lonlat[:, 1] > 52) & (lonlat[:, 1] < 53))
    np.testing.assert_allclose(q.lonlat_to_world(lonlat), world, atol=1e-6)
    np.testing.assert_array_equal(q.sample(lonlat, "lonlat"), want)
    outside = np.array([[0.0, 0.0, 0.0]])
    with pytest.raises(quadstack.OutOfRangeError, match=r"point 0 .*CRS coordinates"):
        q.sample(outside, "world")
    assert q.sample(outside, "world", outside=9)[0] == 9


def test_world_borehole(utm):
    q, a, g = utm
    x, y = 500_000 + 25 * 10.5, 5_800_000 + 25 * 7.5
    b = q.borehole(x, y, "world", frame=False)
    v = q.borehole(10, 7, frame=False)
    np.testing.assert_array_equal(b["unit"], v["unit"])
    np.testing.assert_allclose(b["top"], -40 + 2 * v["top"])
    np.testing.assert_allclose(b["bottom"], -40 + 2 * v["bottom"])
    np.testing.assert_allclose(b["thickness"], 2 * v["thickness"])
    lon, lat, _ = q.world_to_lonlat([x, y, 0])
    np.testing.assert_array_equal(q.borehole(lon, lat, "lonlat", frame=False)["unit"], v["unit"])
    with pytest.raises(quadstack.OutOfRangeError, match="footprint"):
        q.borehole(0, 0, "world")


def test_surface_world(utm):
    q, a, g = utm
    s = q.surface(1, "top", coords="world")
    v = q.surface(1, "top")
    np.testing.assert_allclose(s.z, -40 + 2 * v.z)
    assert s.geotransform == (500_000.0, 25.0, 0.0, 5_800_000.0, 0.0, 25.0)
    assert s.epsg == 32631 and s.coords == "world"


def test_no_georef(qs_volume):
    for call in (
        lambda: qs_volume.sample([[0, 0, 0]], "world"),
        lambda: qs_volume.sample([[0, 0, 0]], "lonlat"),
        lambda: qs_volume.borehole(0, 0, "world"),
        lambda: qs_volume.lonlat_to_world([0, 0, 0]),
    ):
        with pytest.raises(quadstack.InvalidArgumentError, match="no georeference"):
            call()


def test_crs_without_lonlat():
    q = quadstack.from_array(np.ones((2, 3, 4), np.uint8), georef={"origin": (0, 0, 0), "spacing": (1, 1, 1)})
    with pytest.raises(quadstack.InvalidArgumentError):
        q.sample([[0, 0, 0]], "lonlat")
    assert q.sample([[0.5, 0.5, 0.5]], "world")[0] == 1
