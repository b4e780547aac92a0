# Converters: raw volumes (+ JSON sidecar), .vdb files, the baseline representations
# behind one interface (qs/convert/representation.h), and the qs CLI.
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GDAL CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(CGAL REQUIRED)
find_package(netCDF CONFIG REQUIRED)

pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
# OpenVDB's own find module (Debian libopenvdb-dev) sets up TBB, Blosc, Boost and friends.
qs_add_openvdb_module_path()
find_package(OpenVDB REQUIRED)

add_library(qsconvert STATIC
  raw/raw.cpp
  common/atomic_file.cpp
  baselines/representation.cpp
  baselines/baseline_file.cpp
  baselines/dense.cpp
  baselines/sbr.cpp
  baselines/octree.cpp
  baselines/gigavoxels.cpp
  baselines/block444.cpp
  baselines/archive.cpp
  baselines/quadstack.cpp
  baselines/openvdb.cpp  # the only translation unit that includes OpenVDB
)
add_library(QuadStack::convert ALIAS qsconvert)
# The baselines' ray casters share libqs's float arithmetic (qs/detail/render_kernel.h).
set_source_files_properties(baselines/dense.cpp baselines/octree.cpp baselines/gigavoxels.cpp baselines/block444.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(qsconvert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/baselines)
target_link_libraries(qsconvert PUBLIC QuadStack::qs QuadStack::geo
  PRIVATE nlohmann_json::nlohmann_json OpenVDB::openvdb PkgConfig::ZSTD PkgConfig::LZMA)
qs_apply_options(qsconvert)

# GIS outputs: surface grids (ESRI ASCII, GeoTIFF via GDAL, OpenEXR) and unit meshes
# (CGAL; mesh.cpp is the only translation unit that includes CGAL); point tables in (CSV
# through GDAL's CSV driver).
add_library(qsgis STATIC
  gis/grid.cpp
  gis/mesh.cpp
  gis/points.cpp
)
target_link_libraries(qsgis PUBLIC qsconvert PRIVATE GDAL::GDAL OpenEXR::OpenEXR CGAL::CGAL)
qs_apply_options(qsgis)

# Rendering outside libqs: PNG (libpng) and OpenEXR images, transfer functions from JSON,
# and the Embree B-rep baseline (embree.cpp is the only translation unit that includes Embree).
find_package(PNG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
add_library(qsrender STATIC
  render/image_io.cpp
  render/tf_json.cpp
  render/embree.cpp
)
target_link_libraries(qsrender PUBLIC qsconvert
  PRIVATE PNG::PNG OpenEXR::OpenEXR nlohmann_json::nlohmann_json embree)
set_source_files_properties(render/embree.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
qs_apply_options(qsrender)

# NetCDF (CF) voxel models in and out.
add_library(qsnetcdf STATIC
  netcdf/netcdf.cpp
)
target_link_libraries(qsnetcdf PUBLIC qsconvert PRIVATE netCDF::netcdf nlohmann_json::nlohmann_json)
qs_apply_options(qsnetcdf)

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
  cli/cmd_surface.cpp
  cli/netcdf_cli.cpp
  cli/world.cpp
  cli/cmd_gen.cpp
  cli/cmd_demo.cpp
  cli/cmd_render.cpp
  cli/cmd_bench.cpp
)
target_link_libraries(qs PRIVATE qsconvert qsrender qsgis qsnetcdf qsgen qsbench CLI11::CLI11 nlohmann_json::nlohmann_json)
set_source_files_properties(cli/cmd_bench.cpp PROPERTIES COMPILE_DEFINITIONS
  "QS_BENCH_PLOT_SCRIPT=\"${PROJECT_SOURCE_DIR}/bench/plots/plot_results.py\";QS_BENCH_VTK_SCRIPT=\"${PROJECT_SOURCE_DIR}/bench/vtk/render_vtk.py\"")
qs_apply_options(qs)
install(TARGETS qs RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
