"""QuadStack.render(): the CPU ray caster of qs/render.h from Python — shapes and types,
the image `qs render` writes for the same options, the transfer-function overrides, the
clip box, and the GIL released while it works."""

from __future__ import annotations

import struct
import subprocess
import zlib

import numpy as np
import pytest

import quadstack
from conftest import iterations_beside, layered


def read_png_rgba(path) -> np.ndarray:
    """The (h, w, 4) uint8 pixels of an 8-bit RGBA, non-interlaced PNG (what `qs render`
    writes), decoded with zlib and the five PNG row filters."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, colour, interlace) == (8, 6, 0)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = 4 * width
    out = np.zeros((height, stride), dtype=np.int32)
    for y in range(height):
        f = raw[y * (stride + 1)]
        row = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        prev = out[y - 1] if y else np.zeros(stride, np.int32)
        if f in (0, 2):
            out[y] = (row + (prev if f == 2 else 0)) & 255
            continue
        cur = np.zeros(stride, np.int32)
        for i in range(stride):
            left = cur[i - 4] if i >= 4 else 0
            up = prev[i]
            if f == 1:
                pred = left
            elif f == 3:
                pred = (left + up) // 2
            else:  # Paeth
                ul = prev[i - 4] if i >= 4 else 0
                p = left + up - ul
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - ul)
                pred = left if pa <= pb and pa <= pc else up if pb <= pc else ul
            cur[i] = (row[i] + pred) & 255
        out[y] = cur
    return out.reshape(height, width, 4).astype(np.uint8)


def png_bytes(rgba: np.ndarray) -> np.ndarray:
    """The bytes `qs render` stores for premultiplied RGBA (qs/convert/render_io.h):
    straight colour, round-half-away from zero of 255 * clamp(v)."""
    a = rgba[..., 3:4]
    with np.errstate(divide="ignore", invalid="ignore"):
        straight = np.where(a > 0, rgba[..., :3] / np.where(a > 0, a, 1), 0)
    full = np.concatenate([straight, a], axis=-1)
    v = (np.clip(full.astype(np.float32), 0, 1) * np.float32(255)).astype(np.float64)  # as float32 in C++
    return np.floor(v + 0.5).astype(np.uint8)


@pytest.fixture(scope="module")
def qs_render():
    a = layered((24, 29, 37), np.uint8, seed=5)
    return quadstack.from_array(a, attributes={1: "Sand", 2: "Clay", 3: "Peat", 4: "Gravel", 5: "Silt"})


def test_shapes_types_and_hits(qs_render):
    rgba, z = qs_render.render((48, 32), view=0, depth=True)
    assert rgba.shape == (32, 48, 4) and rgba.dtype == np.float32
    assert z.shape == (32, 48) and z.dtype == np.float32
    hit = np.isfinite(z)
    assert 0 < hit.sum() < hit.size
    # Surface mode is opaque where it hits and leaves the transparent background elsewhere.
    np.testing.assert_array_equal(rgba[hit, 3], 1.0)
    np.testing.assert_array_equal(rgba[~hit], 0.0)
    assert (z[hit] > 0).all()
    only_rgba = qs_render.render((48, 32), view=0)
    np.testing.assert_array_equal(only_rgba, rgba)


@pytest.mark.parametrize("mode", ["surface", "composite"])
@pytest.mark.parametrize("view", [0, 4])
def test_same_image_as_the_cli(qs_render, cli, tmp_path, mode, view):
    path = tmp_path / "q.qs"
    qs_render.save(str(path))
    png = tmp_path / "q.png"
    subprocess.run(
        [cli, "render", str(path), "-o", str(png), "--size", "40x30", "--view", str(view), "--mode", mode,
         "--hide", "2", "--opacity", "3=0.5", "--clip", "1,2,0,35,27,20", "--background", "0.1,0.2,0.3,1"],
        check=True, capture_output=True,
    )
    rgba = qs_render.render(
        (40, 30), view=view, mode=mode, hide=["Clay"], opacity={"Peat": 0.5},
        clip=((1, 2, 0), (35, 27, 20)), background=(0.1, 0.2, 0.3, 1.0),
    )
    np.testing.assert_array_equal(read_png_rgba(png), png_bytes(rgba))


def test_transfer_function_overrides(qs_render):
    present = [int(v) for v in np.unique(qs_render[:, :, :])]  # 0 too: there is no nodata
    _, z = qs_render.render((40, 30), depth=True)
    # Nothing shown: every ray misses.
    rgba, z_none = qs_render.render((40, 30), hide=present, depth=True)
    assert np.isinf(z_none).all() and (rgba == 0).all()
    _, z_vis = qs_render.render((40, 30), visible={v: False for v in present}, depth=True)
    assert np.isinf(z_vis).all()
    # Opaque values in composite mode: the first run is the surface hit (same depth).
    rgba_c, z_c = qs_render.render((40, 30), mode="composite", opacity={v: 1.0 for v in present}, depth=True)
    np.testing.assert_array_equal(z_c, z)
    # A colour override changes only the colour of that unit's pixels.
    red = qs_render.render((40, 30), colors={v: (1.0, 0.0, 0.0) for v in present})
    hit = np.isfinite(z)
    assert (red[hit, 1] == 0).all() and (red[hit, 0] > 0).all()
    # A clip box shows a subset of the voxels: nothing in front of the unclipped surface.
    _, z_clip = qs_render.render((40, 30), clip=((2, 2, 2), (30, 25, 18)), depth=True)
    both = np.isfinite(z_clip) & hit
    assert both.any() and (z_clip[both] >= z[both]).all()
    # The orbit camera at the standard view's parameters is that view.
    np.testing.assert_array_equal(
        qs_render.render((40, 30), view=2), qs_render.render((40, 30), camera=(215.0, 55.0, 0.6))
    )


def test_bad_arguments(qs_render):
    with pytest.raises(quadstack.InvalidArgumentError):
        qs_render.render((40, 30), mode="xray")
    with pytest.raises(quadstack.OutOfRangeError):
        qs_render.render((40, 30), view=5)
    with pytest.raises(quadstack.InvalidArgumentError):
        qs_render.render((40, 30), view=1, camera=(0.0, 10.0, 1.0))
    with pytest.raises(quadstack.InvalidArgumentError):
        qs_render.render((40, 30), clip=((0, 0, 0), (99, 5, 5)))
    with pytest.raises(quadstack.InvalidArgumentError):
        qs_render.render((40, 30), opacity={1: 2.0})
    with pytest.raises(quadstack.InvalidArgumentError):
        qs_render.render((0, 30))
    with pytest.raises(quadstack.NotFoundError):
        qs_render.render((40, 30), hide=["Basalt"])


@pytest.mark.parametrize("exaggeration", ["auto", 3.0])
@pytest.mark.parametrize("ortho", [False, True])
def test_real_proportions_and_orthographic_as_the_cli(cli, tmp_path, exaggeration, ortho):
    g = quadstack.Georeference.from_origin_spacing((120000.0, 480000.0, -12.0), (100.0, 100.0, 0.5), epsg=28992)
    q = quadstack.from_array(layered((24, 29, 37), np.uint8, seed=5), georef=g)
    path = tmp_path / "g.qs"
    q.save(str(path))
    png = tmp_path / "g.png"
    args = [cli, "render", str(path), "-o", str(png), "--size", "40x30", "--view", "1", "--exaggeration", str(exaggeration)]
    subprocess.run(args + (["--ortho"] if ortho else []), check=True, capture_output=True)
    rgba = q.render((40, 30), view=1, exaggeration=exaggeration, ortho=ortho)
    np.testing.assert_array_equal(read_png_rgba(png), png_bytes(rgba))
    # Another exaggeration, or the other projection, is another image.
    assert not np.array_equal(rgba, q.render((40, 30), view=1, exaggeration=1.0, ortho=ortho))
    assert not np.array_equal(rgba, q.render((40, 30), view=1, exaggeration=exaggeration, ortho=not ortho))


def test_bad_exaggeration(qs_render):
    for bad in ("tall", 0.0, -2.0, float("inf")):
        with pytest.raises(quadstack.InvalidArgumentError, match="exaggeration"):
            qs_render.render((8, 8), exaggeration=bad)


def test_render_releases_the_gil():
    q = quadstack.from_array(layered((64, 96, 128), np.uint8, seed=21))
    q.render((8, 8))  # the renderer (and its mipmaps) is made once, outside the measured call
    during = iterations_beside(lambda: q.render((320, 180), view=4, mode="composite", threads=1))
    assert during > 100, f"{during} iterations of the other thread during render()"
