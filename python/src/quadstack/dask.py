"""Tiled build on Dask: one .qs file from tiles built as Dask tasks.

    import dask.array as da, quadstack.dask
    arr = da.from_zarr("model.zarr")                      # (z, y, x), uint8/16/32, lazy
    q = quadstack.dask.build(arr, "model.qs", tile=1024)  # or an xarray Dataset / DataArray

The volume's columns are cut into tiles (the quadtree's nodes at one depth, at most
``tile`` columns a side; see ``qs/tiled.h``). Each tile is one task: it computes its slab
``arr[:, y0:y1, x0:x1]`` (only the input chunks it needs), builds that tile's QuadStack
and returns its bytes (a small .qs file). The caller's process assembles the tiles in one
pass and writes the file. Tasks run on whatever scheduler is active: dask's threads or
processes, or a ``dask.distributed`` cluster when a Client exists::

    from dask.distributed import Client
    client = Client("tcp://scheduler:8786")   # every worker needs quadstack installed
    quadstack.dask.build(arr, "model.qs", tile=1024)

The file's bytes depend only on the input, the tile size and the build options: not on
the scheduler, the number of workers or threads, or the order in which tiles finish (the
metadata has no creation time for that reason). Memory per worker is one tile's slab and
its build; the caller holds the tiles' bytes (about the size of the output file).
"""

from __future__ import annotations

import os
import sys
from typing import Any, Mapping

import numpy as np

from . import _core
from ._api import QuadStack
from ._errors import DtypeError, InvalidArgumentError

__all__ = ["build", "tile_grid"]

_DTYPES = {np.dtype(np.uint8): "uint8", np.dtype(np.uint16): "uint16", np.dtype(np.uint32): "uint32"}


def tile_grid(shape: tuple[int, int, int], tile: int = 1024) -> list[tuple[int, int, int, int]]:
    """The tiles of a (d, h, w) volume: ``(x0, y0, w, h)`` each, in the order of the file."""
    d, h, w = (int(n) for n in shape)
    return [tuple(r) for r in _core.tile_grid(w, h, d, int(tile))]  # type: ignore[misc]


def _build_tile(block: Any, options: Mapping[str, Any]) -> bytes:
    """One task: the tile's voxels (d, th, tw) -> the bytes of the tile's .qs."""
    a = np.ascontiguousarray(np.asarray(block))
    # Tiles are assembled into one tree, which relocates stacks, not brick leaves (format 1.1).
    core = _core.Core.build(a, mipmaps=False, threads=int(options.get("threads", 1)), bricks=False, **options["build"])
    return core.to_bytes()


def _show_progress(progress: bool | None) -> bool:
    return sys.stderr.isatty() if progress is None else bool(progress)


def _client() -> Any:
    try:
        from distributed import get_client
    except ImportError:
        return None
    try:
        return get_client()
    except ValueError:
        return None


def build(
    data: Any,
    out: str | os.PathLike[str] | None = None,
    *,
    tile: int = 1024,
    variable: str | None = None,
    dims: tuple[str, str, str] | None = None,
    codec: str = "auto",
    block_size: int | None = None,
    merge: bool = True,
    nodata: int | None = None,
    georef: Any = None,
    attributes: Any = None,
    mipmaps: bool = True,
    threads_per_tile: int = 1,
    progress: bool | None = None,
    metadata: Mapping[str, Any] | None = None,
) -> QuadStack:
    """Builds a QuadStack tile by tile as Dask tasks and, with ``out``, writes it.

    Args:
        data: a 3D dask or numpy array in (z, y, x) order of uint8/uint16/uint32, or an
            xarray DataArray or Dataset (``variable`` picks the data variable when there
            are several; the axes are found as :func:`quadstack.from_xarray` finds them,
            or given as ``dims=(z, y, x)``; coordinates, CRS, flags and fill value give
            the georeference, attribute table and nodata as there).
        out: the .qs path to write (atomically), or None.
        tile: tile size, a power of two of at least 16 (columns a side at most).
        codec, block_size, merge: as for :func:`quadstack.from_array`, per tile.
        nodata, georef, attributes: as for :func:`quadstack.from_array`.
        mipmaps: store the min-max mipmaps (built by the caller after assembly).
        threads_per_tile: threads inside each tile's build (the tiles themselves are
            the parallelism); the bytes do not depend on it.
        progress: a progress bar (tqdm when installed, else dask's) on stderr; default
            when stderr is a terminal.
        metadata: extra keys for the JSON metadata section.
    """
    import dask

    kwargs: dict[str, Any] = {}
    if nodata is not None:
        kwargs["nodata"] = nodata
    if georef is not None:
        kwargs["georef"] = georef
    if attributes is not None:
        kwargs["attributes"] = attributes
    source_format = "array"
    if hasattr(data, "data_vars"):  # an xarray Dataset
        names = [n for n, v in data.data_vars.items() if v.ndim == 3] if variable is None else [variable]
        if len(names) != 1:
            raise InvalidArgumentError(
                f"the Dataset has {len(names)} 3D variables {names}: pass variable= to pick one"
            )
        data = data[names[0]]
    if hasattr(data, "dims") and hasattr(data, "coords"):  # an xarray DataArray
        from ._xarray import xarray_inputs

        source_format = "xarray"
        data, kwargs = xarray_inputs(data, dims=dims, kwargs=kwargs)
    if getattr(data, "ndim", None) != 3:
        raise InvalidArgumentError(f"build needs a 3D array, got {getattr(data, 'ndim', None)} dimensions")
    dtype = np.dtype(data.dtype)
    if dtype.newbyteorder("=") not in _DTYPES:
        raise DtypeError(f"build takes uint8, uint16 or uint32 values, got {dtype} (quantise float data first)")
    d, h, w = (int(n) for n in data.shape)
    grid = tile_grid((d, h, w), tile)
    build_options = {"codec": codec, "block_size": block_size or 0, "merge": merge, "nodata": kwargs.get("nodata")}
    options = {"threads": threads_per_tile, "build": build_options}
    tasks = [
        dask.delayed(_build_tile, pure=True)(data[:, y0 : y0 + th, x0 : x0 + tw], options)
        for (x0, y0, tw, th) in grid
    ]
    show = _show_progress(progress)
    client = _client()
    results: list[bytes | None] = [None] * len(tasks)
    if client is not None:
        from distributed import as_completed

        futures = client.compute(tasks)
        index = {f.key: i for i, f in enumerate(futures)}
        bar = _tqdm(len(futures), show)
        for f, r in as_completed(futures, with_results=True):
            results[index[f.key]] = r
            f.release()
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
    else:
        bar = _tqdm(len(tasks), show)
        if bar is not None:
            from dask.callbacks import Callback

            class _Tick(Callback):  # one tick per finished tile task
                def _posttask(self, key: Any, result: Any, dsk: Any, state: Any, id: Any) -> None:
                    if isinstance(result, bytes):
                        bar.update(1)

            with _Tick():
                results = list(dask.compute(*tasks))
            bar.close()
        elif show:
            from dask.diagnostics import ProgressBar

            with ProgressBar(out=sys.stderr):
                results = list(dask.compute(*tasks))
        else:
            results = list(dask.compute(*tasks))
    core = _core.assemble_tiles(
        w, h, d, _DTYPES[dtype.newbyteorder("=")], kwargs.get("nodata"), int(tile), results, mipmaps=mipmaps
    )
    q = QuadStack(core)
    meta: dict[str, Any] = {
        "creator": f"quadstack-python {_core.VERSION}",
        "source": {"format": source_format, "dtype": str(dtype), "axis_order": "zyx"},
        "build": {"merge": merge, "codec": codec, "block": block_size or "auto", "mipmaps": mipmaps, "tile": int(tile)},
    }
    if metadata:
        meta.update(metadata)
    q.metadata = meta
    if kwargs.get("attributes") is not None:
        q.attributes = kwargs["attributes"]
    if kwargs.get("georef") is not None:
        q.georef = kwargs["georef"]
    if out is not None:
        q.save(out)
    return q


def _tqdm(total: int, show: bool) -> Any:
    if not show:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc="quadstack tiles", unit="tile", file=sys.stderr)
