#!/usr/bin/env bash
# The GPU benchmark: QuadStack GL against dense GL (renderer/bench/bench_gl.cpp) on every
# dataset family, the five standard views, surface and composite mode, 1280 x 720, on EGL.
# Made to run in one short call on a machine with an NVIDIA GPU that has neither this
# project's build dependencies nor a network:
#
#   bench/gpu/run.sh pack [BUILD]   here: builds the target qs_bench_gl only (in BUILD,
#                                   default build/) and copies it with the shared libraries
#                                   it needs into .gpu/ (ignored by git), except glibc and
#                                   the GL/EGL dispatch libraries, which the GPU machine's
#                                   driver (libglvnd) provides
#   bench/gpu/run.sh run [OUT]      there (or here, on Mesa): runs the benchmark from .gpu/
#                                   and writes OUT/gl.csv, OUT/report.md and OUT/log.txt
#                                   (OUT default bench/results/gpu)
#
# run takes its settings from the environment: QS_GPU_SCALE (default 1, the paper's
# resolutions), QS_GPU_SIZE (1280x720), QS_GPU_FRAMES (3), QS_GPU_FAMILIES (all six
# families of the paper), QS_GPU_VIEWS (0,1,2,3,4), QS_GPU_MODES (surface,composite).
# Where .gl/*.deb exist (libglvnd, libegl1, ... fetched beside the checkout for a bare
# machine), run unpacks them first. renderer/README.md ("GPU") says how to read the table.
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/../.."
BUNDLE=.gpu
log() { printf '[gpu] %s\n' "$*" >&2; }

pack() {
  local build=${1:-build}
  [ -f "$build/build.ninja" ] || { log "$build/ is not configured: run ./quadstack.sh build first"; exit 2; }
  log "building qs_bench_gl in $build/"
  cmake --build "$build" --target qs_bench_gl >/dev/null
  rm -rf "$BUNDLE" && mkdir -p "$BUNDLE/lib"
  cp "$build/bin/qs_bench_gl" "$BUNDLE/"
  # Every resolved dependency but the C library and the GL vendor-neutral dispatch
  # (the GPU driver's libGLX/libEGL must be the ones loaded).
  ldd "$build/bin/qs_bench_gl" | awk '$3 ~ /^\// {print $3}' | while read -r lib; do
    case "$(basename "$lib")" in
      libc.so*|libm.so*|libpthread.so*|libdl.so*|librt.so*|ld-linux*|libGL.so*|libEGL.so*|libGLX.so*|\
      libGLdispatch.so*|libOpenGL.so*|libGLESv2.so*) ;;
      # The C++ runtime goes aside: the GPU driver may need a newer one than this one.
      libstdc++.so*|libgcc_s.so*) mkdir -p "$BUNDLE/runtime" && cp -L "$lib" "$BUNDLE/runtime/" ;;
      *) cp -L "$lib" "$BUNDLE/lib/" ;;
    esac
  done
  git rev-parse --short HEAD > "$BUNDLE/commit" 2>/dev/null || echo unknown > "$BUNDLE/commit"
  log "packed $(du -sh "$BUNDLE" | cut -f1) into $BUNDLE/ (commit $(cat "$BUNDLE/commit"))"
}

run() {
  local out=${1:-bench/results/gpu}
  [ -x "$BUNDLE/qs_bench_gl" ] || { log "no $BUNDLE/qs_bench_gl: run 'bench/gpu/run.sh pack' first"; exit 2; }
  mkdir -p "$out"
  if compgen -G ".gl/*.deb" >/dev/null; then
    for f in .gl/*.deb; do dpkg -x "$f" /; done
    ldconfig
  fi
  # NVIDIA's EGL vendor file, where the driver is mounted but not registered with libglvnd.
  local vendor=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
  [ -z "${__EGL_VENDOR_LIBRARY_FILENAMES:-}" ] && [ -f "$vendor" ] && export __EGL_VENDOR_LIBRARY_FILENAMES=$vendor
  # The bundled C++ runtime only where the machine's is older than the one built with.
  local libs="$PWD/$BUNDLE/lib" newest sys
  newest=$(grep -ao 'GLIBCXX_3\.4\.[0-9]*' "$BUNDLE/runtime/libstdc++.so.6" 2>/dev/null | sort -t. -k3 -n | tail -1)
  sys=$(ldconfig -p | awk '/libstdc\+\+\.so\.6 .*x86-64/ {print $NF; exit}')
  if [ -n "$newest" ] && ! { [ -n "$sys" ] && grep -aq "$newest" "$sys"; }; then libs="$libs:$PWD/$BUNDLE/runtime"; fi
  local fams=${QS_GPU_FAMILIES:-strata,terrain1,terrain2,battery,wing,magnetic}
  {
    echo "# date: $(date -u +%FT%TZ); commit: $(cat "$BUNDLE/commit" 2>/dev/null || echo unknown)"
    echo "# host: $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
    command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader | sed 's/^/# gpu: /'
  } > "$out/log.txt"
  log "benchmark: families $fams, scale ${QS_GPU_SCALE:-1}, ${QS_GPU_SIZE:-1280x720}"
  LD_LIBRARY_PATH="$libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$BUNDLE/qs_bench_gl" \
    --scale "${QS_GPU_SCALE:-1}" --size "${QS_GPU_SIZE:-1280x720}" --frames "${QS_GPU_FRAMES:-3}" \
    --families "$fams" --views "${QS_GPU_VIEWS:-0,1,2,3,4}" --modes "${QS_GPU_MODES:-surface,composite}" \
    --csv "$out/gl.csv" 2>&1 | tee -a "$out/log.txt"
  python3 bench/gpu/report.py "$out/gl.csv" "$out/log.txt" > "$out/report.md"
  log "wrote $out/gl.csv, $out/report.md, $out/log.txt"
}

case "${1:-}" in
  pack) shift; pack "$@" ;;
  run) shift; run "$@" ;;
  *) sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
