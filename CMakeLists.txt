cmake_minimum_required(VERSION 3.25)
project(QuadStack VERSION 1.0.0 DESCRIPTION "Compact, directly renderable layered volumes" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QS_BUILD_TESTS "Build the tests" ON)
option(QS_BUILD_BENCH "Build the benchmarks" ON)
option(QS_BUILD_FUZZERS "Build libFuzzer targets (where clang++ and its libFuzzer runtime are installed)" ON)
set(QS_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(QuadStackOptions)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
# The optional features (QS_WITH_VDB, QS_WITH_GIS, ...: AUTO, ON or OFF; see the module).
include(QuadStackFeatures)

add_subdirectory(libqs)
add_subdirectory(datasets-gen)
add_subdirectory(converters)
if(QS_HAVE_GL)
  add_subdirectory(renderer)
endif()
# Python bindings (QS_WITH_PYTHON; AUTO: when a Python with nanobind is found, not with
# QS_SANITIZE): pytest runs through ctest (tests/CMakeLists.txt); `pip install ./python`
# builds the same module standalone.
set(QS_PYTHON_BUILT OFF)
if(QS_WITH_PYTHON STREQUAL "ON" OR (QS_WITH_PYTHON STREQUAL "AUTO" AND NOT QS_SANITIZE))
  add_subdirectory(python)
endif()
if(QS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)  # the suite (qs bench) and its programs with QS_BUILD_BENCH
add_subdirectory(format-spec)

# --- install + export: find_package(QuadStack) gives QuadStack::qs ------------------
include(CMakePackageConfigHelpers)
set(QS_CONFIG_STATIC OFF)
if(NOT QS_SHARED)
  set(QS_CONFIG_STATIC ON)
endif()
install(EXPORT QuadStackTargets NAMESPACE QuadStack:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/QuadStack
        COMPONENT libqs)
configure_package_config_file(cmake/QuadStackConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/QuadStackConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/QuadStack)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/QuadStackConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/QuadStackConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/QuadStackConfigVersion.cmake"
              cmake/FindGeographicLib.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/QuadStack COMPONENT libqs)
