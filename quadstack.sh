#!/usr/bin/env bash
# QuadStack: one entry point for setting up, building, demonstrating, testing and
# benchmarking. On Debian 12 as root it installs what is missing with apt-get.
#
#   ./quadstack.sh demo     build the qs CLI only, then run the main job on the embedded default dataset
#   ./quadstack.sh test     set up .venv (Python bindings), build, then run every test (ctest, in parallel)
#   ./quadstack.sh build    install what is missing, configure and build into build/
#   ./quadstack.sh bench    build, then run the benchmark suite [--quick|--paper] (bench/README.md)
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")"

BUILD_DIR=${QS_BUILD_DIR:-build}
JOBS=${QS_JOBS:-$(nproc)}
# Python environment for the bindings' build and tests (python/requirements-dev.txt).
VENV=${QS_VENV:-.venv}

# Debian 12 packages: what `qs` (the demo) builds with, and what the whole build and its
# tests need besides.
DEMO_DEPS=(
  cmake ninja-build g++ pkg-config
  libzstd-dev liblzma-dev zlib1g-dev libxxhash-dev libtbb-dev nlohmann-json3-dev libcli11-dev
  libpng-dev libopenexr-dev
  libopenvdb-dev libboost-iostreams-dev libembree-dev
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libgeographiclib-dev libgdal-dev libnetcdf-dev libproj-dev
  libglfw3-dev libimgui-dev libepoxy-dev libegl-dev libgl-dev
  libssl-dev
)
DEPS=(
  "${DEMO_DEPS[@]}"
  git ca-certificates
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenvdb-tools geographiclib-tools gdal-bin netcdf-bin
  libgl1-mesa-dri libegl-mesa0 xvfb xauth
  libfreetype-dev fonts-dejavu-core
  clang libclang-rt-14-dev
  python3-dev python3-venv python3-pip
  zstd xz-utils
)

log() { printf '[quadstack] %s\n' "$*" >&2; }

# install_deps PACKAGE...: installs those of them that are missing.
install_deps() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]})) || return 0
  command -v apt-get >/dev/null || { log "missing packages (${missing[*]}) and no apt-get: install them by hand"; exit 1; }
  local sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  log "installing ${#missing[@]} missing packages: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# Creates $VENV with python/requirements-dev.txt (nanobind, scikit-build-core, numpy,
# pytest, pandas, xarray from PyPI); quiet and quick when it is already there. The
# interpreter is Debian's python3 (python3-dev/-venv in DEPS) unless QS_PYTHON names one.
setup_python() {
  local py=${QS_PYTHON:-} req=python/requirements-dev.txt
  [ -n "$py" ] || { [ -x /usr/bin/python3 ] && py=/usr/bin/python3 || py=python3; }
  if [ ! -x "$VENV/bin/python" ]; then
    log "creating the Python environment $VENV/ ($py)"
    "$py" -m venv "$VENV"
  fi
  if ! cmp -s "$req" "$VENV/.quadstack-requirements"; then
    log "installing the Python packages of $req into $VENV/"
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$req"
    cp "$req" "$VENV/.quadstack-requirements"
  fi
}

# configure [ON|OFF]: the tests, benchmarks and fuzzers built (ON) or not (the demo).
configure() {
  local all=${1:-ON} args=()
  # With the environment there, the build finds nanobind in it (QS_BUILD_PYTHON=AUTO).
  local py=""
  [ -x "$VENV/bin/python" ] && py="$(cd "$VENV" && pwd)/bin/python"
  [ -n "$py" ] && args+=("-DPython_EXECUTABLE=$py")
  if [ ! -f "$BUILD_DIR/build.ninja" ]; then
    log "configuring into $BUILD_DIR/"
    cmake -G Ninja -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DQS_BUILD_TESTS="$all" -DQS_BUILD_BENCH="$all" \
      -DQS_BUILD_FUZZERS="$all" ${QS_CMAKE_ARGS:-} "${args[@]}" >/dev/null
  elif [ "$all" = ON ] && ! grep -qx "QS_BUILD_TESTS:BOOL=ON" "$BUILD_DIR/CMakeCache.txt"; then
    log "reconfiguring $BUILD_DIR/ with the tests, benchmarks and fuzzers"
    cmake -S . -B "$BUILD_DIR" -DQS_BUILD_TESTS=ON -DQS_BUILD_BENCH=ON -DQS_BUILD_FUZZERS=ON "${args[@]}" >/dev/null
  elif [ -n "$py" ] && ! grep -qx "Python_EXECUTABLE:[A-Z]*=$py" "$BUILD_DIR/CMakeCache.txt"; then
    log "reconfiguring $BUILD_DIR/ for the Python bindings ($py)"
    cmake -S . -B "$BUILD_DIR" "${args[@]}" >/dev/null
  fi
}

build() {
  install_deps "${DEPS[@]}"
  [ -z "${WITH_PYTHON:-}" ] || setup_python
  configure ON
  log "building ($JOBS jobs)"
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

# The demo needs the qs CLI only: its packages, and the target qs (in a build folder
# configured before with everything, still only qs and what it links are built).
build_demo() {
  install_deps "${DEMO_DEPS[@]}"
  if [ -f "$BUILD_DIR/build.ninja" ]; then configure ON; else configure OFF; fi
  log "building qs ($JOBS jobs)"
  cmake --build "$BUILD_DIR" -j "$JOBS" --target qs
}

cmd=${1:-help}
shift || true
case "$cmd" in
  build) build ;;
  demo) build_demo; "$BUILD_DIR/bin/qs" demo "$@" ;;
  test)
    WITH_PYTHON=1 build
    log "running tests"
    ctest --test-dir "$BUILD_DIR" -j "$JOBS" --output-on-failure --timeout 900 "$@"
    ;;
  bench)
    build
    # matplotlib for the plots, in a virtual environment of its own under the build folder.
    py=$(bench/plots/venv.sh "$BUILD_DIR/bench-venv") || { log "no Python with matplotlib: plots skipped"; py=""; }
    QS_BENCH_PYTHON=$py "$BUILD_DIR/bin/qs" bench "$@"
    ;;
  help|-h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//' ;;
  *) log "unknown command '$cmd' (expected demo, test, build or bench)"; exit 2 ;;
esac
