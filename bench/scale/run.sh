#!/usr/bin/env bash
# The scale benchmark: tiled builds of 1, 3 and 10 G voxels of terrain1 generated band by
# band (nothing dense held whole), each verified voxel for voxel against the generator
# with the streaming decoder; lazy xarray access on the 3 G-voxel file; qs decode and the
# NetCDF export of a 2048 x 2048 x 300 file. Results (JSON lines) go to OUT (default
# bench/results/scale.jsonl); the big files go to WORK (default /tmp/qs-scale) and are
# deleted after each step. Runs under nice -n 19. QS_SCALE_STEPS picks the steps (default
# "1 3 10 export": the builds of 1, 3 and 10 G voxels, then the 2048 x 2048 x 300 steps).
#   bench/scale/run.sh [BUILD_DIR] [WORK] [OUT]
set -euo pipefail
BUILD=${1:-build}
WORK=${2:-/tmp/qs-scale}
OUT=${3:-bench/results/scale.jsonl}
mkdir -p "$WORK" "$(dirname "$OUT")"
: > "$OUT"
STEPS=" ${QS_SCALE_STEPS:-1 3 10 export} "
N="nice -n 19"
# The Python of the bindings' environment (xarray, dask), as quadstack.sh sets it up.
PY=${QS_PYTHON:-${QS_VENV:-.venv}/bin/python}
[ -x "$PY" ] || PY=python3
load() { cut -d' ' -f1-3 /proc/loadavg; }
note() { echo "{\"note\": \"$1\", \"load\": \"$(load)\", \"date\": \"$(date -u +%FT%TZ)\"}" >> "$OUT"; }

# Tiled builds at 1, 3, 10 G voxels (150 voxels deep: 2560^2, 4480^2, 8192^2 columns).
for dims in "2560 2560 150" "4480 4480 150" "8192 8192 150"; do
  case $dims in 2560*) g=1 ;; 4480*) g=3 ;; *) g=10 ;; esac
  [[ "$STEPS" == *" $g "* ]] || continue
  note "build $dims"
  $N "$BUILD/bin/qs_scale" --family terrain1 --dims $dims --tile 1024 --workers 2 --verify \
    --out "$WORK/scale.qs" >> "$OUT"
  if [ "$dims" = "4480 4480 150" ]; then
    # Lazy open and one column on this ~3 G-voxel file.
    note "lazy $dims"
    PYTHONPATH="$BUILD/python" $N "$PY" bench/scale/lazy_open.py "$WORK/scale.qs" >> "$OUT"
  fi
  rm -f "$WORK/scale.qs"
done

# Streaming decode and NetCDF export of 2048 x 2048 x 300 (1.26 G voxels).
[[ "$STEPS" == *" export "* ]] || { note "done"; exit 0; }
note "gen 2048x2048x300"
$N "$BUILD/bin/qs" gen terrain1 "$WORK/big.qs" --dims 2048 2048 300 --no-progress > /dev/null
# Full decode into memory (Python to_array(), median of 5).
note "decode_memory"
PYTHONPATH="$BUILD/python" $N "$PY" - "$WORK/big.qs" >> "$OUT" <<'PYEOF'
import json, statistics, sys, time
import quadstack
q = quadstack.open(sys.argv[1])
times = []
for _ in range(5):
    t = time.perf_counter()
    a = q.to_array()
    times.append(time.perf_counter() - t)
    del a
m = statistics.median(times)
print(json.dumps({"step": "decode_memory", "dims": list(q.shape)[::-1], "seconds": m, "voxels_per_second": q.size / m}))
PYEOF
for step in decode netcdf reencode raw_convert; do
  note "$step"
  t0=$(date +%s.%N)
  case $step in
    decode) $N /usr/bin/time -f '%M' -o "$WORK/rss" "$BUILD/bin/qs" decode --no-progress "$WORK/big.qs" "$WORK/big.raw" > /dev/null ;;
    netcdf) $N /usr/bin/time -f '%M' -o "$WORK/rss" "$BUILD/bin/qs" convert --no-progress "$WORK/big.qs" "$WORK/big.nc" > /dev/null ;;
    reencode) $N /usr/bin/time -f '%M' -o "$WORK/rss" "$BUILD/bin/qs" convert --no-progress "$WORK/big.qs" "$WORK/re.qs" --no-mipmaps > /dev/null ;;
    raw_convert) $N /usr/bin/time -f '%M' -o "$WORK/rss" "$BUILD/bin/qs" convert --no-progress "$WORK/big.raw" "$WORK/fromraw.qs" --no-mipmaps > /dev/null ;;
  esac
  t1=$(date +%s.%N)
  echo "{\"step\": \"$step\", \"dims\": [2048, 2048, 300], \"seconds\": $(echo "$t1 - $t0" | bc), \"peak_rss_kb\": $(cat "$WORK/rss")}" >> "$OUT"
  [ "$step" = netcdf ] && rm -f "$WORK/big.nc"
done
rm -f "$WORK"/big.* "$WORK"/re.qs "$WORK"/fromraw.qs "$WORK"/*.json "$WORK/rss"
note "done"
