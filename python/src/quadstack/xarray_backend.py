"""xarray backend: ``xr.open_dataset("model.qs", engine="quadstack")``.

Opening maps the file and reads its header, directory and optional sections; no voxel
is decoded. A file of several variables gives one data variable each, named as in the
file. The variable (``quadstack``, dims ``("z", "y", "x")``, with the coordinates
and CRS of :meth:`quadstack.QuadStack.to_xarray`) is lazily indexed: ``.sel()`` /
``.isel()`` decode only the box they select, and ``chunks=`` gives a dask array whose
chunks are box decodes of the mapped file (``chunks={}``: whole columns of 256 x 256,
the backend's preferred chunks). The array pickles as the file's path, so dask workers,
threads, processes or a distributed cluster open the file themselves.
"""

from __future__ import annotations

import os
import threading
from typing import Any, Iterable

import numpy as np

try:
    from xarray.backends import BackendArray, BackendEntrypoint
    from xarray.core import indexing
except ImportError:  # pragma: no cover - xarray is optional
    BackendArray = object  # type: ignore[assignment,misc]
    BackendEntrypoint = object  # type: ignore[assignment,misc]
    indexing = None  # type: ignore[assignment]

__all__ = ["QuadStackBackendEntrypoint", "QuadStackFileArray"]


class QuadStackFileArray:
    """Numpy-style basic slicing of a .qs file by path, opened on first use in each
    process (a memory map, shared by the threads of the process)."""

    def __init__(self, path: str, verify: bool = True, variable: str | None = None) -> None:
        from . import open as qs_open

        self.path = os.fspath(path)
        self.verify = verify
        self.variable = variable  # of a file of several variables; None: variable 0
        q = qs_open(self.path, verify=verify)
        if variable is not None:
            q = q[variable]
        self.shape: tuple[int, int, int] = q.shape
        self.dtype = q.dtype
        self.ndim = 3
        self._q: Any = q
        self._lock = threading.Lock()

    def _open(self) -> Any:
        if self._q is None:
            with self._lock:
                if self._q is None:
                    from . import open as qs_open

                    q = qs_open(self.path, verify=self.verify)
                    self._q = q[self.variable] if self.variable is not None else q
        return self._q

    def __getitem__(self, key: Any) -> np.ndarray:
        return np.asarray(self._open()[key])

    def __getstate__(self) -> dict[str, Any]:
        return {"path": self.path, "verify": self.verify, "variable": self.variable, "shape": self.shape, "dtype": self.dtype}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.ndim = 3
        self._q = None
        self._lock = threading.Lock()


class QuadStackBackendArray(BackendArray):  # type: ignore[misc,valid-type]
    def __init__(self, source: QuadStackFileArray) -> None:
        self.source = source
        self.shape = source.shape
        self.dtype = np.dtype(source.dtype)

    def __getitem__(self, key: Any) -> np.ndarray:
        return indexing.explicit_indexing_adapter(key, self.shape, indexing.IndexingSupport.BASIC, self._raw)

    def _raw(self, key: tuple[Any, ...]) -> np.ndarray:
        return self.source[key]


class QuadStackBackendEntrypoint(BackendEntrypoint):  # type: ignore[misc,valid-type]
    description = "QuadStack .qs files (layered volumes), lazily decoded box by box"
    url = "https://pypi.org/project/quadstack/"
    open_dataset_parameters = ("filename_or_obj", "drop_variables", "verify", "name")

    def guess_can_open(self, filename_or_obj: Any) -> bool:
        try:
            return os.fspath(filename_or_obj).lower().endswith(".qs")
        except TypeError:
            return False

    def open_dataset(  # type: ignore[override]
        self,
        filename_or_obj: Any,
        *,
        drop_variables: str | Iterable[str] | None = None,
        verify: bool = True,
        name: str | None = None,
    ) -> Any:
        from ._xarray import default_chunks, to_xarray, variable_name

        source = QuadStackFileArray(os.fspath(filename_or_obj), verify=verify)
        lazy = indexing.LazilyIndexedArray(QuadStackBackendArray(source))
        q = source._open()
        if q.variables:
            # A file of several variables: every one, each lazily decoded from its own tree.
            import xarray as xr

            arrays = {}
            for v in q.variables:
                src = QuadStackFileArray(os.fspath(filename_or_obj), verify=verify, variable=v)
                da = to_xarray(q[v], data=indexing.LazilyIndexedArray(QuadStackBackendArray(src)), mask_nodata=False)
                da.encoding["preferred_chunks"] = default_chunks(src.shape)
                arrays[v] = da
            ds = xr.Dataset(arrays)
            if drop_variables:
                ds = ds.drop_vars([drop_variables] if isinstance(drop_variables, str) else list(drop_variables))
            return ds
        # The stored integers with _FillValue as an attribute (CF-encoded): the values stay
        # lazily indexed; xr.decode_cf (or xr.open_dataset's decoding of other engines) masks.
        da = to_xarray(q, data=lazy, mask_nodata=False)
        name = name or variable_name(q)
        da.encoding["preferred_chunks"] = default_chunks(source.shape)
        ds = da.to_dataset(name=name)
        if drop_variables:
            ds = ds.drop_vars([drop_variables] if isinstance(drop_variables, str) else list(drop_variables))
        return ds
