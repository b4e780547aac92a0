# quadstack Python bindings: the nanobind module quadstack._core over libqs.
#
# Two ways in:
#  - from the project's top-level build (QS_WITH_PYTHON): links the project's libqs and
#    lays the importable package out in ${CMAKE_BINARY_DIR}/python/quadstack, where the
#    ctest-registered pytest runs import it;
#  - standalone, as the scikit-build-core backend of `pip install ./python` /
#    `pip wheel ./python`: builds libqs from ../libqs as a static library (against the
#    system's xxhash, PROJ and GeographicLib) into the extension and installs the package
#    (component "python", the only one the wheel takes).
cmake_minimum_required(VERSION 3.25)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(QS_PYTHON_STANDALONE ON)
  # One version for the library and the package: the top-level project's.
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/../CMakeLists.txt" qs_project_line REGEX "^project\\(QuadStack VERSION")
  string(REGEX MATCH "VERSION ([0-9.]+)" _ "${qs_project_line}")
  project(QuadStack VERSION ${CMAKE_MATCH_1} DESCRIPTION "QuadStack Python bindings" LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/../cmake")
  include(GNUInstallDirs)
  include(QuadStackOptions)
  find_package(Threads REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
  pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
  set(QS_SHARED OFF CACHE BOOL "" FORCE)  # libqs goes into the extension
  add_subdirectory(../libqs libqs EXCLUDE_FROM_ALL)
else()
  set(QS_PYTHON_STANDALONE OFF)
endif()

# nanobind from the interpreter's site-packages (PyPI: Debian 12 does not package it).
if(QS_WITH_PYTHON STREQUAL "AUTO")
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
else()
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
endif()
if(Python_FOUND)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(QS_WITH_PYTHON STREQUAL "AUTO")
  find_package(nanobind CONFIG QUIET)
  if(NOT nanobind_FOUND)
    message(STATUS "Python bindings: off (no Python with nanobind; ./quadstack.sh test sets one up in .venv)")
    set(QS_PYTHON_BUILT OFF PARENT_SCOPE)
    return()
  endif()
else()
  find_package(nanobind CONFIG REQUIRED)
endif()
message(STATUS "Python bindings: on (${Python_EXECUTABLE}, nanobind ${nanobind_VERSION})")

# One extension from several files, one topic each (bindings.h lists them).
nanobind_add_module(_core NB_STATIC NOMINSIZE NB_SUPPRESS_WARNINGS
  src/quadstack/_core.cpp
  src/quadstack/metadata.cpp
  src/quadstack/quadstack.cpp
  src/quadstack/queries.cpp
  src/quadstack/render.cpp)
# qs/bench/process_memory.h (header-only): the peak resident set beside a build's statistics.
target_include_directories(_core PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../bench/include")
target_link_libraries(_core PRIVATE QuadStack::qs QuadStack::geo)
qs_apply_options(_core)

set(QS_PYTHON_SOURCES
  src/quadstack/__init__.py
  src/quadstack/_api.py
  src/quadstack/_errors.py
  src/quadstack/_pyvista.py
  src/quadstack/_xarray.py
  src/quadstack/dask.py
  src/quadstack/xarray_backend.py
  src/quadstack/_core.pyi
  src/quadstack/py.typed
)

if(QS_PYTHON_STANDALONE)
  install(TARGETS _core LIBRARY DESTINATION quadstack COMPONENT python)
else()
  # The importable package in the build tree: the extension beside copies of the sources.
  set(pkg "${CMAKE_BINARY_DIR}/python/quadstack")
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${pkg}")
  set(copies)
  foreach(f ${QS_PYTHON_SOURCES})
    get_filename_component(n "${f}" NAME)
    add_custom_command(OUTPUT "${pkg}/${n}" COMMAND ${CMAKE_COMMAND} -E copy_if_different
                       "${CMAKE_CURRENT_SOURCE_DIR}/${f}" "${pkg}/${n}" DEPENDS "${f}" VERBATIM)
    list(APPEND copies "${pkg}/${n}")
  endforeach()
  # Package metadata beside it, so that importlib.metadata finds the entry points of
  # pyproject.toml (xarray's engine="quadstack") in the build tree as in an install.
  set(dist "${CMAKE_BINARY_DIR}/python/quadstack-${PROJECT_VERSION}.dist-info")
  file(WRITE "${dist}/METADATA" "Metadata-Version: 2.1\nName: quadstack\nVersion: ${PROJECT_VERSION}\n")
  file(WRITE "${dist}/entry_points.txt"
       "[xarray.backends]\nquadstack = quadstack.xarray_backend:QuadStackBackendEntrypoint\n")
  add_custom_target(quadstack_python ALL DEPENDS ${copies} _core)
  set(QS_PYTHON_BUILT ON PARENT_SCOPE)
  set(QS_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python" PARENT_SCOPE)
  set(QS_PYTHON_EXECUTABLE "${Python_EXECUTABLE}" PARENT_SCOPE)
endif()

if(NOT QS_PYTHON_STANDALONE)
  # The C++ half of python/bench/bench.py: the same batch sample loop without Python.
  add_executable(qs_sample_timing bench/sample_timing.cpp)
  target_include_directories(qs_sample_timing PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../bench/include")
  target_link_libraries(qs_sample_timing PRIVATE QuadStack::qs)
  qs_apply_options(qs_sample_timing)
endif()
