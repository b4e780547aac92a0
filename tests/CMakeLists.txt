# The suite tests every optional feature but GL (tests/gl/, with QS_WITH_GL).
foreach(f VDB GIS NETCDF EMBREE)
  if(NOT QS_HAVE_${f})
    message(FATAL_ERROR "The tests need ${QS_FEATURE_${f}_DOC}, and the build is ${QS_${f}_ABSENT}: "
                        "configure with -DQS_BUILD_TESTS=OFF, or with QS_WITH_${f}=AUTO and its packages installed")
  endif()
endforeach()
find_package(GTest REQUIRED)
include(GoogleTest)
# The GIS tests (gis/, cli/) read their outputs back with the libraries that wrote them.
find_package(GDAL CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(CGAL REQUIRED)
find_package(netCDF CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)

# Unit tests: one binary per module folder keeps builds incremental.
add_executable(qs_core_tests
  core/test_core.cpp
  core/test_build.cpp
  core/test_matching.cpp
  core/test_query.cpp
  core/test_stream.cpp
  core/test_reliability.cpp
  core/test_dataset.cpp
  core/test_bricks.cpp
)
target_include_directories(qs_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(qs_core_tests PRIVATE QS_VECTOR_DIR="${PROJECT_SOURCE_DIR}/format-spec/vectors")
target_link_libraries(qs_core_tests PRIVATE QuadStack::qs GTest::gtest GTest::gtest_main)
qs_apply_options(qs_core_tests)
gtest_discover_tests(qs_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "core;quick")

find_package(OpenSSL REQUIRED)
find_package(PNG REQUIRED)
add_executable(qs_gen_tests
  gen/test_gen.cpp
)
target_link_libraries(qs_gen_tests PRIVATE QuadStack::gen qsconvert OpenSSL::Crypto PNG::PNG GTest::gtest GTest::gtest_main)
target_compile_definitions(qs_gen_tests PRIVATE QS_GEN_SHA_TABLE="${PROJECT_SOURCE_DIR}/datasets-gen/sha256.txt")
qs_apply_options(qs_gen_tests)
gtest_discover_tests(qs_gen_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gen)

# find_package(QuadStack) from a separate project.
add_test(NAME consumer_find_package
         COMMAND ${CMAKE_COMMAND} -DBIN=${CMAKE_BINARY_DIR} -DSRC=${CMAKE_SOURCE_DIR}
                 "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}" -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer_find_package PROPERTIES LABELS install)

# libqs's file code (format/libqs_sources.cmake: what reading, querying and writing files
# calls) compiled once under AddressSanitizer and UndefinedBehaviorSanitizer, at -O1 without
# debug info, inside this (Release) build: shared by the sanitized format tests
# (format/CMakeLists.txt) and the sanitized CLI (cli/sanitized.cmake), which link it with
# the same flags.
option(QS_FORMAT_SANITIZED_TESTS "Build and run the format tests under ASan + UBSan" ON)
option(QS_CLI_SANITIZED_TESTS "Build qs_asan and run CLI tests under ASan + UBSan" ON)
if(QS_FORMAT_SANITIZED_TESTS OR QS_CLI_SANITIZED_TESTS)
  include(format/libqs_sources.cmake)
  add_library(qs_libqs_asan OBJECT ${QS_LIBQS_SOURCES})
  target_include_directories(qs_libqs_asan PUBLIC ${QS_LIBQS_INCLUDES})
  target_link_libraries(qs_libqs_asan PUBLIC ${QS_LIBQS_LINK})
  target_compile_features(qs_libqs_asan PUBLIC cxx_std_20)
  qs_apply_options(qs_libqs_asan)
  target_compile_options(qs_libqs_asan PUBLIC -O1 -g0 -fsanitize=address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer)
  target_link_options(qs_libqs_asan PUBLIC -fsanitize=address,undefined)
endif()

add_subdirectory(baselines)
add_subdirectory(cli)

add_executable(qs_geo_tests geo/test_geo.cpp)
target_include_directories(qs_geo_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qs_geo_tests PRIVATE QuadStack::qs QuadStack::geo GTest::gtest GTest::gtest_main)
qs_apply_options(qs_geo_tests)
gtest_discover_tests(qs_geo_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "geo;quick")

# Layer surfaces, grids, meshes and NetCDF (libqs surface query and converters/gis, netcdf).
# test_mesh.cpp is the only test file that includes CGAL.
find_package(ZLIB REQUIRED)  # test_vtk.cpp decompresses the VTK files it reads
add_executable(qs_gis_tests
  gis/test_surface.cpp
  gis/test_grid.cpp
  gis/test_mesh.cpp
  gis/test_netcdf.cpp
  gis/test_vtk.cpp
)
target_include_directories(qs_gis_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qs_gis_tests PRIVATE QuadStack::qs qsgis qsnetcdf GDAL::GDAL OpenEXR::OpenEXR CGAL::CGAL
  netCDF::netcdf nlohmann_json::nlohmann_json ZLIB::ZLIB GTest::gtest GTest::gtest_main)
qs_apply_options(qs_gis_tests)
gtest_discover_tests(qs_gis_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gis)

add_subdirectory(codec)
add_subdirectory(render)
if(QS_HAVE_GL)
  add_subdirectory(gl)
endif()
add_subdirectory(format)
add_subdirectory(fuzz)

# The benchmark suite (QS_BUILD_BENCH).
if(QS_BUILD_BENCH)
  # The benchmark suite (qs bench): usage errors, a tiny complete run (every output file,
  # no timing checked), and the deterministic sizes of the --quick datasets against the
  # committed bench/results/quick-sizes.csv: a commit that changes a size must update it.
  set(QS_BENCH_OUT ${CMAKE_CURRENT_BINARY_DIR}/bench)
  # qs_bench_test(NAME RC REGEX ARG...): `qs ARG...` exits with RC and prints REGEX.
  function(qs_bench_test name rc regex)
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:qs>;${ARGN}" -DRC=${rc} "-DREGEX=${regex}"
             -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.cmake)
  endfunction()
  qs_bench_test(bench_help 0 "--paper" bench --help)
  # The heightfield entropy probe (bench/codec/hf_entropy.cpp) on a vector of five
  # 70 x 50 heightfields, four of them over a lower top of the same node.
  add_test(NAME bench_hf_entropy COMMAND qs_hf_entropy
           ${PROJECT_SOURCE_DIR}/format-spec/vectors/block16_layered_70x50x48_u8.qs --json)
  set_tests_properties(bench_hf_entropy PROPERTIES LABELS bench
    PASS_REGULAR_EXPRESSION "\"records\": 5, \"samples\": 17500, \"with_lower\": 4, \"bits_per_height\": {\"file\": 3\\.3591")
  qs_bench_test(bench_bad_family 2 "unknown dataset family 'nope'" bench --families nope --out ${QS_BENCH_OUT}/bad)
  qs_bench_test(bench_tiny_run 0 "wrote .*report.md" bench --scale 0.0625 --families strata,wing --builds 1
                --queries 5000 --columns 64 --decodes 1 --no-plots --out ${QS_BENCH_OUT}/tiny)
  add_test(NAME bench_quick_sizes COMMAND qs bench --quick --compare ${PROJECT_SOURCE_DIR}/bench/results/quick-sizes.csv
           --out ${QS_BENCH_OUT}/quick-sizes)
  # qs bench compare: the logic on hand-written runs (qs_bench_tests), the CLI on two tiny
  # runs of different seeds (sizes change: exit 1) and on a run against itself (exit 0).
  find_package(nlohmann_json REQUIRED)
  add_executable(qs_bench_tests bench/test_compare.cpp)
  target_link_libraries(qs_bench_tests PRIVATE qsbench nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  qs_apply_options(qs_bench_tests)
  add_test(NAME bench_compare_logic COMMAND qs_bench_tests)
  set(qs_cmp_run bench --scale 0.0625 --families strata --reps dense,sbr,gigavoxels --builds 2 --queries 2000 --columns 16
      --decodes 1 --render-size 32x18 --no-plots --no-vtk --no-images)
  qs_bench_test(bench_compare_run_a 0 "load guard: " ${qs_cmp_run} --out ${QS_BENCH_OUT}/cmp-a)
  qs_bench_test(bench_compare_run_b 0 "load guard: " ${qs_cmp_run} --seed 2 --out ${QS_BENCH_OUT}/cmp-b)
  set_tests_properties(bench_compare_run_a bench_compare_run_b PROPERTIES FIXTURES_SETUP bench_cmp_runs)
  qs_bench_test(bench_compare_itself 0 "same: 0 sizes changed, 0 timings slower"
                bench compare ${QS_BENCH_OUT}/cmp-a ${QS_BENCH_OUT}/cmp-a)
  qs_bench_test(bench_compare_seeds 1 "SIZE CHANGED strata/sbr/memory_bytes"
                bench compare ${QS_BENCH_OUT}/cmp-a ${QS_BENCH_OUT}/cmp-b)
  qs_bench_test(bench_compare_json 1 "\"sizes_changed\": [1-9]" bench compare ${QS_BENCH_OUT}/cmp-a ${QS_BENCH_OUT}/cmp-b --json)
  qs_bench_test(bench_compare_missing 2 "cannot read .*no-such-run/results.json"
                bench compare ${QS_BENCH_OUT}/cmp-a ${QS_BENCH_OUT}/no-such-run)
  set_tests_properties(bench_compare_itself bench_compare_seeds bench_compare_json bench_compare_missing
    PROPERTIES FIXTURES_REQUIRED bench_cmp_runs)
  set_tests_properties(bench_help bench_bad_family bench_tiny_run bench_quick_sizes bench_compare_logic
    bench_compare_run_a bench_compare_run_b bench_compare_itself bench_compare_seeds bench_compare_json
    bench_compare_missing PROPERTIES LABELS bench)
  set_tests_properties(bench_quick_sizes PROPERTIES PASS_REGULAR_EXPRESSION "sizes match" TIMEOUT 600)
endif()

# Python bindings (python/, QS_BUILD_PYTHON): every pytest file is one ctest test so that
# they run in parallel; the package is imported from the build tree, the CLI comes from
# $QS_CLI. python_wheel checks the packaging path: `pip wheel ./python`, installed into
# a temporary folder and imported from there.
if(QS_PYTHON_BUILT)
  file(GLOB qs_pytest_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/tests/test_*.py)
  set(qs_pytest_env "PYTHONPATH=${QS_PYTHON_PACKAGE_DIR}" "QS_CLI=$<TARGET_FILE:qs>" "PYTHONDONTWRITEBYTECODE=1")
  foreach(f ${qs_pytest_files})
    get_filename_component(n "${f}" NAME_WE)
    add_test(NAME python_${n} COMMAND ${QS_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
             --rootdir ${PROJECT_SOURCE_DIR}/python ${f} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_${n} PROPERTIES LABELS python ENVIRONMENT "${qs_pytest_env}")
  endforeach()
  add_test(NAME python_wheel COMMAND ${QS_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/python/tests/wheel_check.py
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/python_wheel)
  set_tests_properties(python_wheel PROPERTIES LABELS "python;packaging" TIMEOUT 900)
endif()
