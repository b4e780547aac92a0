# Converters: raw volumes (+ JSON sidecar), .vdb files, the baseline representations
# behind one interface (qs/convert/representation.h), and the qs CLI.
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)

pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
find_package(ZLIB REQUIRED)  # VTK XML output (common/vtk.cpp): vtkZLibDataCompressor blocks

add_library(qsconvert STATIC
  raw/raw.cpp
  common/atomic_file.cpp
  common/vtk.cpp
  baselines/representation.cpp
  baselines/baseline_file.cpp
  baselines/dense.cpp
  baselines/sbr.cpp
  baselines/octree.cpp
  baselines/gigavoxels.cpp
  baselines/block444.cpp
  baselines/archive.cpp
  baselines/quadstack.cpp
)
add_library(QuadStack::convert ALIAS qsconvert)
if(QS_HAVE_VDB)  # OpenVDB files and the openvdb baseline (cmake/QuadStackFeatures.cmake)
  target_sources(qsconvert PRIVATE baselines/openvdb.cpp)  # the only translation unit that includes OpenVDB
  target_link_libraries(qsconvert PRIVATE OpenVDB::openvdb)
endif()
set(qs_representation_defs "")
if(QS_HAVE_VDB)
  list(APPEND qs_representation_defs QS_HAVE_VDB=1)
endif()
if(QS_HAVE_NETCDF)  # the netcdf4 baseline: NetCDF-4 through netcdf-c (netcdf4.cpp only)
  target_sources(qsconvert PRIVATE baselines/netcdf4.cpp)
  target_link_libraries(qsconvert PRIVATE netCDF::netcdf)
  list(APPEND qs_representation_defs QS_HAVE_NETCDF=1)
endif()
set_source_files_properties(baselines/representation.cpp PROPERTIES COMPILE_DEFINITIONS "${qs_representation_defs}")
# The baselines' ray casters share libqs's float arithmetic (qs/detail/render_kernel.h).
set_source_files_properties(baselines/dense.cpp baselines/octree.cpp baselines/gigavoxels.cpp baselines/block444.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(qsconvert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/baselines)
target_link_libraries(qsconvert PUBLIC QuadStack::qs QuadStack::geo
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::ZSTD PkgConfig::LZMA ZLIB::ZLIB)
qs_apply_options(qsconvert)

# GIS outputs (QS_WITH_GIS): surface grids (ESRI ASCII, GeoTIFF via GDAL, OpenEXR) and
# unit meshes (CGAL; mesh.cpp is the only translation unit that includes CGAL); point
# tables in (CSV through GDAL's CSV driver).
if(QS_HAVE_GIS)
  add_library(qsgis STATIC
    gis/grid.cpp
    gis/mesh.cpp
    gis/points.cpp
  )
  target_link_libraries(qsgis PUBLIC qsconvert PRIVATE GDAL::GDAL OpenEXR::OpenEXR CGAL::CGAL)
  qs_apply_options(qsgis)
endif()

# Rendering outside libqs: PNG (libpng) and OpenEXR images, transfer functions from JSON,
# and (QS_WITH_EMBREE) the Embree B-rep baseline (embree.cpp is the only translation unit
# that includes Embree).
find_package(PNG REQUIRED)
add_library(qsrender STATIC
  render/image_io.cpp
  render/tf_json.cpp
)
target_link_libraries(qsrender PUBLIC qsconvert
  PRIVATE PNG::PNG OpenEXR::OpenEXR nlohmann_json::nlohmann_json)
if(QS_HAVE_EMBREE)
  target_sources(qsrender PRIVATE render/embree.cpp)
  target_link_libraries(qsrender PRIVATE embree)
  set_source_files_properties(render/embree.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
if(QS_HAVE_TEXT)
  target_sources(qsrender PRIVATE render/overlay.cpp)
  target_link_libraries(qsrender PRIVATE Freetype::Freetype)
  set_source_files_properties(render/overlay.cpp PROPERTIES COMPILE_DEFINITIONS "QS_FONT_FILE=\"${QS_FONT_FILE}\"")
endif()
qs_apply_options(qsrender)

# NetCDF (CF) voxel models in and out (QS_WITH_NETCDF).
if(QS_HAVE_NETCDF)
  add_library(qsnetcdf STATIC
    netcdf/netcdf.cpp
  )
  target_link_libraries(qsnetcdf PUBLIC qsconvert PRIVATE netCDF::netcdf nlohmann_json::nlohmann_json)
  qs_apply_options(qsnetcdf)
endif()

add_executable(qs
  cli/main.cpp
  cli/cli.cpp
  cli/progress.cpp
  cli/report.cpp
  cli/cmd_convert.cpp
  cli/convert_formats.cpp
  cli/cmd_info.cpp
  cli/cmd_query.cpp
  cli/cmd_decode.cpp
  cli/cmd_validate.cpp
  cli/cmd_georef.cpp
  cli/world.cpp
  cli/cmd_gen.cpp
  cli/cmd_demo.cpp
  cli/cmd_render.cpp
)
target_link_libraries(qs PRIVATE qsconvert qsrender qsgen qsbench_headers CLI11::CLI11 nlohmann_json::nlohmann_json)
# qs bench, the benchmark suite, with QS_BUILD_BENCH (the demo's build leaves it out).
if(QS_BUILD_BENCH)
  target_sources(qs PRIVATE cli/cmd_bench.cpp)
  target_link_libraries(qs PRIVATE qsbench)
  target_compile_definitions(qs PRIVATE QS_HAVE_BENCH=1)
endif()
# The subcommands and formats of the optional features (QS_HAVE_<NAME>, QS_<NAME>_ABSENT).
qs_feature_definitions(qs)
if(QS_HAVE_GIS)
  target_sources(qs PRIVATE cli/cmd_surface.cpp)
  target_link_libraries(qs PRIVATE qsgis)
endif()
if(QS_HAVE_NETCDF)
  target_sources(qs PRIVATE cli/netcdf_cli.cpp)
  target_link_libraries(qs PRIVATE qsnetcdf)
endif()
set_source_files_properties(cli/cmd_bench.cpp PROPERTIES COMPILE_DEFINITIONS
  "QS_BENCH_PLOT_SCRIPT=\"${PROJECT_SOURCE_DIR}/bench/plots/plot_results.py\";QS_BENCH_VTK_SCRIPT=\"${PROJECT_SOURCE_DIR}/bench/vtk/render_vtk.py\";QS_BENCH_ZARR_SCRIPT=\"${PROJECT_SOURCE_DIR}/bench/zarr/zarr_rows.py\"")
qs_apply_options(qs)
# A light build of the CLI. Every subcommand includes CLI11 (header-only) and most
# nlohmann/json: their headers are parsed once, into a precompiled header, rather than in
# each of the CLI's translation units (ccache caches compilations that use it only with
# sloppiness pch_defines,time_macros: set here for the qs target when the launcher is
# ccache). Most of such a unit's time then goes into optimising the inline functions of
# the two libraries that it instantiates: the CLI's own code parses options, calls the
# libraries (built -O3, where the work is done) and prints, so it is compiled -O1 (some 40 %
# less time than -O3; IEEE arithmetic without contraction, so the same results).
target_compile_options(qs PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
target_precompile_headers(qs PRIVATE
  <CLI/CLI.hpp> <nlohmann/json.hpp>
  <algorithm> <chrono> <cstdio> <filesystem> <functional> <iostream> <memory> <optional> <sstream>
  <string> <vector>)
qs_ccache_pch_launcher(qs)
# And the subcommands are compiled six to a translation unit (a unity build): each unit
# instantiates and optimises the two libraries' inline functions once, not once per
# subcommand (50 CPU-s instead of 112 for the CLI's units on the 2-core machine). The
# subcommands' file-local names must therefore differ from one file to the next.
set_target_properties(qs PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
install(TARGETS qs RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
