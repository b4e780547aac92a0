option(QS_SHARED "Build libqs as a shared library" ON)
configure_file(include/qs/version.h.in "${CMAKE_CURRENT_BINARY_DIR}/include/qs/version.h" @ONLY)

set(QS_SOURCES
  src/status.cpp
  src/volume.cpp
  src/attributes.cpp
  src/georef.cpp
  src/sbr.cpp
  src/matching.cpp
  src/codec.cpp
  src/block_codec.cpp
  src/brick_codec.cpp
  src/rice_codec.cpp
  src/lossy.cpp
  src/mipmap.cpp
  src/decoded.cpp
  src/inspect.cpp
  src/build/build.cpp
  src/build/sequences.cpp
  src/build/tree.cpp
  src/build/layout.cpp
  src/build/encode.cpp
  src/build/stats.cpp
  src/build/bricks.cpp
  src/query.cpp
  src/stream.cpp
  src/tiled_build.cpp
  src/validate.cpp
  src/io/container.cpp
  src/io/sections.cpp
  src/io/posix.cpp
  src/io/dataset.cpp
  src/io/compact.cpp
  src/source.cpp
  src/summary.cpp
  src/surface.cpp
  src/render.cpp
  src/render_quadstack.cpp
  src/io/atomic.cpp
)
# The ray casters and the baselines' must evaluate the same float expressions the same
# way (qs/detail/render_kernel.h): no contraction into fused multiply-adds.
set_source_files_properties(src/render.cpp src/render_quadstack.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
if(QS_SHARED)
  add_library(quadstack SHARED ${QS_SOURCES})
else()
  add_library(quadstack STATIC ${QS_SOURCES})
endif()
add_library(QuadStack::qs ALIAS quadstack)
set_target_properties(quadstack PROPERTIES OUTPUT_NAME quadstack VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME qs)
target_include_directories(quadstack PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The core needs the standard library, xxhash (checksums) and liblzma (compressed
# sections) only (zstd is the baselines', not libqs's). A static libqs passes them on to
# whoever links it: the installed config finds them as PkgConfig::QuadStack_XXHASH and
# PkgConfig::QuadStack_LZMA (cmake/QuadStackConfig.cmake.in).
target_link_libraries(quadstack PUBLIC Threads::Threads
  PRIVATE $<BUILD_INTERFACE:PkgConfig::XXHASH> $<INSTALL_INTERFACE:PkgConfig::QuadStack_XXHASH>
          $<BUILD_INTERFACE:PkgConfig::LZMA> $<INSTALL_INTERFACE:PkgConfig::QuadStack_LZMA>)
target_compile_features(quadstack PUBLIC cxx_std_20)
qs_apply_options(quadstack)

# Georeferencing beyond the affine map (qs/geo.h: CRS descriptions, lon/lat, boreholes):
# PROJ and GeographicLib, in a target of its own so that libqs does not need them.
find_package(GeographicLib REQUIRED)
find_package(PROJ REQUIRED CONFIG)
if(QS_SHARED)
  add_library(qsgeo SHARED src/geo.cpp)
else()
  add_library(qsgeo STATIC src/geo.cpp)
endif()
add_library(QuadStack::geo ALIAS qsgeo)
set_target_properties(qsgeo PROPERTIES OUTPUT_NAME quadstack-geo VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME geo)
target_link_libraries(qsgeo PUBLIC quadstack PRIVATE PROJ::proj GeographicLib::GeographicLib)
qs_apply_options(qsgeo)

# Component "libqs": the libraries, headers and CMake package alone (what the static
# consumer test installs).
install(TARGETS quadstack qsgeo EXPORT QuadStackTargets COMPONENT libqs
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/qs DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT libqs FILES_MATCHING PATTERN "*.h")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/qs/version.h" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/qs
        COMPONENT libqs)
