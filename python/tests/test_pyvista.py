"""QuadStack.to_pyvista: the volume as VTK ImageData and a unit's surface or solid as
PolyData, in world coordinates, read back through VTK's own file formats."""

from __future__ import annotations

import numpy as np
import pytest

import quadstack
from conftest import layered

pv = pytest.importorskip("pyvista")

UNITS = {1: "Sand", 2: "Clay", 3: "Peat", 4: "Gravel", 5: "Silt"}


def georef(rotation=0.0, vertical="up"):
    return quadstack.Georeference.from_origin_spacing(
        (120000.0, 480000.0, -12.0), (100.0, 100.0, 0.5), rotation, vertical, epsg=28992
    )


@pytest.fixture(scope="module")
def vol():
    return layered()


@pytest.mark.parametrize("rotation,vertical", [(0.0, "up"), (30.0, "up"), (0.0, "down")])
def test_volume_cells_are_the_voxels_in_world_coordinates(vol, rotation, vertical):
    q = quadstack.from_array(vol, georef=georef(rotation, vertical), attributes=UNITS)
    grid = q.to_pyvista()
    d, h, w = vol.shape
    assert isinstance(grid, pv.ImageData)
    assert grid.dimensions == (w + 1, h + 1, d + 1)
    name = grid.active_scalars_name
    np.testing.assert_array_equal(grid.cell_data[name], vol.ravel())
    # Cell centres are the voxel centres mapped through the georeference.
    rng = np.random.default_rng(5)
    idx = rng.integers(0, vol.size, 50)
    k, j, i = np.unravel_index(idx, vol.shape)
    expected = q.georef.voxel_to_world(np.stack([i + 0.5, j + 0.5, k + 0.5], 1).astype(np.float64))
    np.testing.assert_allclose(grid.cell_centers().points[idx], expected, rtol=0, atol=1e-6)
    assert list(grid.field_data["unit_names"]) == list(UNITS.values())
    assert int(grid.field_data["epsg"][0]) == 28992


def test_volume_blanks_nodata_and_round_trips_through_vti(vol, tmp_path):
    q = quadstack.from_array(vol, nodata=0, georef=georef())
    grid = q.to_pyvista()
    ghost = grid.cell_data["vtkGhostType"]
    np.testing.assert_array_equal(ghost != 0, vol.ravel() == 0)
    assert int(grid.field_data["nodata"][0]) == 0
    assert "vtkGhostType" not in q.to_pyvista(mask_nodata=False).cell_data
    path = tmp_path / "volume.vti"
    grid.save(path)
    back = pv.read(path)
    np.testing.assert_array_equal(back.cell_data[grid.active_scalars_name], vol.ravel())
    np.testing.assert_allclose(back.bounds, grid.bounds)


def present_cells(z):
    p = ~np.isnan(z)
    return int((p[:-1, :-1] & p[1:, :-1] & p[:-1, 1:] & p[1:, 1:]).sum())


def test_surface_vertices_lie_on_the_unit_top(vol, tmp_path):
    q = quadstack.from_array(vol, georef=georef(), attributes=UNITS)
    poly = q.to_pyvista("Clay")
    assert isinstance(poly, pv.PolyData)
    top = q.surface("Clay", coords="world").z
    assert poly.n_cells == 2 * present_cells(top)
    # Each vertex is a column centre at the unit's world top there.
    def on_grid(mesh, z):
        ij = q.georef.world_to_voxel(np.asarray(mesh.points, dtype=np.float64))
        i, j = np.floor(ij[:, 0]).astype(int), np.floor(ij[:, 1]).astype(int)
        np.testing.assert_allclose(ij[:, :2] - np.stack([i, j], 1), 0.5, atol=1e-6)
        np.testing.assert_allclose(mesh.points[:, 2], z[j, i], atol=1e-6)

    on_grid(poly, top)
    assert poly.field_data["unit_name"][0] == "Clay"
    bottom = q.to_pyvista("Clay", which="bottom")
    assert bottom.n_cells == poly.n_cells
    on_grid(bottom, q.surface("Clay", "bottom", coords="world").z)
    path = tmp_path / "clay.vtp"
    poly.save(path)
    assert pv.read(path).n_cells == poly.n_cells


@pytest.mark.parametrize("vertical", ["up", "down"])
def test_solid_is_closed_and_outward(vol, vertical):
    q = quadstack.from_array(vol, georef=georef(vertical=vertical), attributes=UNITS)
    solid = q.to_pyvista("Clay", kind="solid")
    assert solid.n_open_edges == 0
    tri = solid.faces.reshape(-1, 4)[:, 1:]
    p = np.asarray(solid.points, dtype=np.float64)
    p = p - p.mean(axis=0)
    signed = np.einsum("ij,ij->i", p[tri[:, 0]], np.cross(p[tri[:, 1]], p[tri[:, 2]])).sum() / 6
    assert signed > 0  # outward normals
    np.testing.assert_allclose(signed, solid.volume, rtol=1e-9)
    assert ("elevation" if vertical == "up" else "depth") in solid.point_data


def test_bad_arguments(vol):
    q = quadstack.from_array(vol, attributes=UNITS)
    with pytest.raises(quadstack.InvalidArgumentError, match="kind must be"):
        q.to_pyvista(kind="mesh")
    with pytest.raises(quadstack.InvalidArgumentError, match="needs a unit"):
        q.to_pyvista(kind="solid")
    with pytest.raises(quadstack.InvalidArgumentError, match="takes no unit"):
        q.to_pyvista("Clay", kind="volume")
    with pytest.raises(quadstack.NotFoundError, match="no unit named"):
        q.to_pyvista("Granite")


# The CLI's own VTK files (qs convert OUT.vti, qs mesh -o OUT.vtp), read by VTK's readers.


def run_cli(cli, *args):
    import subprocess

    r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


@pytest.mark.parametrize("rotation,vertical,planes", [(0.0, "up", 0), (30.0, "up", 5), (0.0, "down", 1)])
def test_cli_vti_is_what_to_pyvista_gives(vol, tmp_path, cli, rotation, vertical, planes):
    q = quadstack.from_array(vol, nodata=0, georef=georef(rotation, vertical), attributes=UNITS)
    q.save(tmp_path / "v.qs")
    run_cli(cli, "convert", tmp_path / "v.qs", tmp_path / "v.vti", "--vti-piece-planes", planes)
    text = (tmp_path / "v.vti").read_bytes()
    pieces = text.count(b"<Piece ")
    assert pieces == (1 if planes == 0 else -(-vol.shape[0] // planes))
    back = pv.read(tmp_path / "v.vti")
    ref = q.to_pyvista()
    assert back.dimensions == ref.dimensions
    name = ref.active_scalars_name
    np.testing.assert_array_equal(back.cell_data[name], vol.ravel())
    assert back.cell_data[name].dtype == np.uint8
    np.testing.assert_array_equal(back.cell_data["vtkGhostType"] != 0, vol.ravel() == 0)
    np.testing.assert_allclose(back.origin, ref.origin, rtol=0, atol=1e-9)
    np.testing.assert_allclose(back.spacing, ref.spacing, rtol=1e-12)
    np.testing.assert_allclose(np.asarray(back.direction_matrix), np.asarray(ref.direction_matrix), atol=1e-12)
    # The shown cells (nodata hidden in both) at the same world positions.
    np.testing.assert_allclose(back.cell_centers().points, ref.cell_centers().points, rtol=0, atol=1e-6)
    for key in ("nodata", "unit_values", "unit_names", "unit_colors", "epsg"):
        np.testing.assert_array_equal(back.field_data[key], ref.field_data[key])
    assert "Amersfoort" in str(back.field_data["crs_wkt"][0])


def test_cli_vti_holds_every_variable(tmp_path, cli):
    from test_variables import dataset, geotop_like

    strat, lithok, _ = geotop_like()
    quadstack.from_xarray(dataset(), vars=["strat", "lithok"]).save(tmp_path / "m.qs")
    r = run_cli(cli, "convert", tmp_path / "m.qs", tmp_path / "m.vti", "--vti-piece-planes", 7)
    assert "cell arrays: strat lithok" in r.stdout
    back = pv.read(tmp_path / "m.vti")
    np.testing.assert_array_equal(back.cell_data["strat"], strat.ravel())
    assert back.cell_data["strat"].dtype == np.uint16
    np.testing.assert_array_equal(back.cell_data["lithok"], lithok.ravel())
    # Hidden where every variable is nodata (0 in both).
    np.testing.assert_array_equal(back.cell_data["vtkGhostType"] != 0, (strat == 0).ravel() & (lithok == 0).ravel())
    assert int(back.field_data["strat_nodata"][0]) == 0 and int(back.field_data["lithok_nodata"][0]) == 0
    assert str(back.field_data["lithok_units"][0]) == "1"
    assert int(back.field_data["epsg"][0]) == 28992
    # One variable picked: unprefixed names, as to_pyvista().
    run_cli(cli, "convert", tmp_path / "m.qs", tmp_path / "l.vti", "--var", "lithok")
    one = pv.read(tmp_path / "l.vti")
    assert "lithok" in one.cell_data and "nodata" in one.field_data


@pytest.mark.parametrize("solid", [False, True])
def test_cli_vtp_is_the_ply_mesh(vol, tmp_path, cli, solid):
    q = quadstack.from_array(vol, georef=georef(vertical="down"), attributes=UNITS)
    q.save(tmp_path / "v.qs")
    extra = ["--solid"] if solid else []
    run_cli(cli, "mesh", tmp_path / "v.qs", "--attr", "Clay", "-o", tmp_path / "c.vtp", *extra)
    run_cli(cli, "mesh", tmp_path / "v.qs", "--attr", "Clay", "-o", tmp_path / "c.ply", *extra)
    vtp, ply = pv.read(tmp_path / "c.vtp"), pv.read(tmp_path / "c.ply")
    assert vtp.n_points == ply.n_points and vtp.n_cells == ply.n_cells > 0
    np.testing.assert_allclose(vtp.points, ply.points, rtol=1e-6)  # the PLY holds float32
    np.testing.assert_array_equal(vtp.faces, ply.faces)
    np.testing.assert_array_equal(vtp.point_data["depth"], np.asarray(vtp.points)[:, 2])
    assert str(vtp.field_data["unit_name"][0]) == "Clay" and int(vtp.field_data["unit_value"][0]) == 2
    assert int(vtp.field_data["epsg"][0]) == 28992
    assert (tmp_path / "c.prj").exists()
    if solid:
        assert vtp.n_open_edges == 0
