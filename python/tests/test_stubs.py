"""The committed stubs of the compiled module are what nanobind's stubgen makes of it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import quadstack

pytest.importorskip("nanobind")


def test_core_stub_is_current(tmp_path):
    committed = Path(__file__).resolve().parents[1] / "src" / "quadstack" / "_core.pyi"
    out = tmp_path / "_core.pyi"
    subprocess.run([sys.executable, "-m", "nanobind.stubgen", "-q", "-m", "quadstack._core", "-o", str(out)], check=True)
    assert out.read_text() == committed.read_text(), (
        "python/src/quadstack/_core.pyi is out of date: regenerate it with "
        "python -m nanobind.stubgen -m quadstack._core -o python/src/quadstack/_core.pyi"
    )


def test_public_api_is_typed():
    pkg = Path(quadstack.__file__).parent
    assert (pkg / "py.typed").exists() and (pkg / "_core.pyi").exists()
    for name in ("from_array", "open", "from_xarray"):
        fn = getattr(quadstack, name)
        assert fn.__doc__ and "return" in fn.__annotations__
