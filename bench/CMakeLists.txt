# Benchmarks: the suite behind `qs bench` (the qsbench library, which the CLI links), the
# micro-benchmarks of the hot paths (micro/) and the stand-alone programs, all with
# QS_BUILD_BENCH. The header-only peak-memory helper (qs/bench/process_memory.h) is for
# every build: the CLI's convert, gen and demo report it.
add_library(qsbench_headers INTERFACE)
target_include_directories(qsbench_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(NOT QS_BUILD_BENCH)
  return()
endif()

find_package(nlohmann_json REQUIRED)
find_package(TBB REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
# OpenVDB_VERSION (for the machine line) comes from cmake/QuadStackFeatures.cmake: empty
# when the build has no OpenVDB (QS_WITH_VDB).

# The paper's tables (bench/paper/*.csv) compiled in, so that a report needs no source tree.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/paper/table1.csv QS_PAPER_TABLE1)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/paper/table2.csv QS_PAPER_TABLE2)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/paper/table1.csv ${CMAKE_CURRENT_SOURCE_DIR}/paper/table2.csv)
configure_file(src/paper_tables.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/paper_tables.cpp @ONLY)

add_library(qsbench STATIC
  src/harness.cpp
  src/child.cpp
  src/measure.cpp
  src/machine.cpp
  src/output.cpp
  src/report.cpp
  src/compare.cpp
  src/vtk.cpp
  src/zarr.cpp
  src/report_paper.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/paper_tables.cpp
)
add_library(QuadStack::bench ALIAS qsbench)
target_link_libraries(qsbench PUBLIC qsbench_headers qsconvert PRIVATE qsrender qsgen nlohmann_json::nlohmann_json TBB::tbb
  PkgConfig::ZSTD PkgConfig::LZMA)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _qs_bt)
set(_qs_vdb_version "${OpenVDB_VERSION}")
if(NOT QS_HAVE_VDB)
  set(_qs_vdb_version "not built (QS_WITH_VDB)")
endif()
set_source_files_properties(src/machine.cpp PROPERTIES COMPILE_DEFINITIONS
  "QS_BENCH_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";QS_BENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";QS_BENCH_CXX_FLAGS=\"${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_qs_bt}}\";QS_BENCH_OPENVDB_VERSION=\"${_qs_vdb_version}\"")
qs_apply_options(qsbench)

find_package(benchmark REQUIRED)

# Layer surfaces from the tree vs a dense decode; mesh sizes before/after simplification.
if(QS_HAVE_GIS)
  add_executable(qs_bench_surface bench_surface.cpp)
  target_include_directories(qs_bench_surface PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(qs_bench_surface PRIVATE QuadStack::qs qsgis benchmark::benchmark)
  qs_apply_options(qs_bench_surface)
endif()

add_subdirectory(micro)
if(QS_HAVE_EMBREE)  # every ray caster, the Embree baseline among them
  add_subdirectory(render)
endif()

# Core figures of the library (bpv, build vs SBR, point and column queries).
# The tiled build at scale (bench/scale/README.md).
add_executable(qs_scale scale/qs_scale.cpp)
target_link_libraries(qs_scale PRIVATE QuadStack::qs qsgen)
qs_apply_options(qs_scale)

# What other heightfield predictors and coders would cost, and how many records repeat,
# measured on a file's own heightfields (docs/ARCHITECTURE.md §12).
add_executable(qs_hf_entropy codec/hf_entropy.cpp)
target_link_libraries(qs_hf_entropy PRIVATE QuadStack::qs PkgConfig::ZSTD PkgConfig::LZMA)
qs_apply_options(qs_hf_entropy)

add_executable(qs_bench_core core/bench_core.cpp)
target_include_directories(qs_bench_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(qs_bench_core PRIVATE QuadStack::qs qsgen)
qs_apply_options(qs_bench_core)
