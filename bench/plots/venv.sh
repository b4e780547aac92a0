#!/usr/bin/env bash
# Makes (once) a Python virtual environment with matplotlib (the benchmark plots) and vtk
# (the VTK rendering rows, bench/vtk/render_vtk.py), zarr (the Zarr rows,
# bench/zarr/zarr_rows.py) and
# prints its python. Usage: bench/plots/venv.sh DIR   (e.g. build/bench-venv)
set -euo pipefail
dir=${1:?usage: venv.sh DIR}
req="$(dirname "$(readlink -f "$0")")/requirements.txt"
if [ ! -x "$dir/bin/python" ] || ! "$dir/bin/python" -c 'import matplotlib, vtk, zarr' 2>/dev/null; then
  printf '[quadstack] making %s with %s\n' "$dir" "$(tr '\n' ' ' <"$req")" >&2
  python3 -m venv "$dir" >&2
  "$dir/bin/python" -m pip install --quiet --disable-pip-version-check -r "$req" >&2
fi
printf '%s\n' "$dir/bin/python"
