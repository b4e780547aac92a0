#!/usr/bin/env bash
# Regenerates the previews of datasets-gen/README.md (small PNGs, about 256 to 512
# pixels per slice).   datasets-gen/make_previews.sh build/bin/qs
set -euo pipefail
QS=${1:?usage: make_previews.sh path/to/qs}
out=$(dirname "$0")/previews
mkdir -p "$out"
while read -r family scale; do
  "$QS" gen "$family" --scale "$scale" --preview "$out/$family.png" >/dev/null
  echo "$out/$family.png (scale $scale)"
done <<'LIST'
strata 1
terrain1 0.5
terrain2 0.5
battery 0.5
wing 0.25
magnetic 0.5
noise 0.25
checker 1
constant 1
single-layer 1
many-runs 0.5
LIST
