"""Packaging check: `pip wheel ./python` builds a wheel that installs and imports on its own.

Run by ctest (python_wheel) with the build's Python:
    python wheel_check.py SOURCE_DIR WORK_DIR
Builds the wheel without build isolation (the environment already has scikit-build-core
and nanobind, so nothing is downloaded), installs it into WORK_DIR/site with pip
--target, then imports it from there in a fresh interpreter that cannot see the build
tree, and round-trips an array through a file. Prints the wheel's name, size and the
seconds each step took. The wheel is compiled without optimisation (build type Debug at
-O0, assertions on): this checks the packaging, and -O0 compiles libqs and the module in a
fraction of the Release build's time; a release wheel is `pip wheel ./python` as it stands.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
import zipfile
from pathlib import Path

SMOKE = r"""
import sys, numpy as np, quadstack
assert quadstack.__file__.startswith(sys.argv[1]), quadstack.__file__
a = (np.arange(6 * 7 * 8) % 5).astype(np.uint16).reshape(6, 7, 8)
q = quadstack.from_array(a, attributes={1: "Sand"})
q.save(sys.argv[2])
r = quadstack.open(sys.argv[2])
assert (r.to_array() == a).all() and r.attributes[0].name == "Sand"
print("imported", quadstack.__version__, "from", quadstack.__file__)
"""


def main() -> int:
    source, work = Path(sys.argv[1]), Path(sys.argv[2])
    shutil.rmtree(work, ignore_errors=True)
    (work / "dist").mkdir(parents=True)
    env = dict(os.environ)
    env.setdefault("CMAKE_BUILD_PARALLEL_LEVEL", "2")
    env.pop("PYTHONPATH", None)
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--disable-pip-version-check",
         "-q", "--config-settings=cmake.build-type=Debug",
         "--config-settings=cmake.define.CMAKE_CXX_FLAGS_DEBUG=-O0",
         "--config-settings=cmake.define.CMAKE_C_FLAGS_DEBUG=-O0",
         "-w", str(work / "dist"), str(source / "python")],
        check=True, env=env,
    )
    t1 = time.perf_counter()
    (wheel,) = (work / "dist").glob("quadstack-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for needed in ("quadstack/__init__.py", "quadstack/_core.pyi", "quadstack/py.typed"):
        assert needed in names, f"{needed} missing from {wheel.name}"
    assert any(n.startswith("quadstack/_core.") and n.endswith(".so") for n in names), names
    assert not any(n.endswith((".cpp", ".h", ".a")) for n in names), names
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--disable-pip-version-check", "-q",
         "--target", str(work / "site"), str(wheel)],
        check=True, env=env,
    )
    t2 = time.perf_counter()
    subprocess.run([sys.executable, "-c", SMOKE, str(work / "site"), str(work / "smoke.qs")], check=True,
                   env={**env, "PYTHONPATH": str(work / "site")}, cwd=work)
    t3 = time.perf_counter()
    print(f"wheel {wheel.name}: {wheel.stat().st_size / 1e6:.1f} MB; build {t1 - t0:.1f} s, install {t2 - t1:.1f} s, "
          f"import and round trip {t3 - t2:.1f} s")
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
