# Baseline representations and converters: the Representation interface over every
# baseline × the test volumes, the formats, and .vdb in and out.
find_package(CLI11 REQUIRED)
qs_add_openvdb_module_path()
find_package(OpenVDB REQUIRED)

add_library(qs_vdb_fixtures STATIC vdb_fixtures.cpp)  # the tests' only OpenVDB translation unit
target_include_directories(qs_vdb_fixtures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qs_vdb_fixtures PUBLIC QuadStack::qs PRIVATE OpenVDB::openvdb)
qs_apply_options(qs_vdb_fixtures)

add_executable(qs_baselines_tests
  test_representations.cpp
  test_formats.cpp
  test_vdb.cpp
)
target_include_directories(qs_baselines_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..
                                                      ${PROJECT_SOURCE_DIR}/converters/baselines)
target_link_libraries(qs_baselines_tests PRIVATE qsconvert qs_vdb_fixtures GTest::gtest GTest::gtest_main)
qs_apply_options(qs_baselines_tests)
# One CTest case per representation (and one for the formats, one for .vdb) rather than
# one per GoogleTest case: the binary runs in seconds, hundreds of processes would not.
foreach(rep dense sbr octree gigavoxels block444 openvdb netcdf4 zstd xz quadstack)
  add_test(NAME baselines_${rep} COMMAND qs_baselines_tests "--gtest_filter=*/${rep}_*:*RandomSamplesMatch/${rep}")
endforeach()
add_test(NAME baselines_formats COMMAND qs_baselines_tests "--gtest_filter=BaselineFile.*:*Block444Test.*:Octree.*:GigaVoxels.*:Netcdf4.*:Representation.*")
add_test(NAME baselines_vdb COMMAND qs_baselines_tests "--gtest_filter=Vdb.*")
set_tests_properties(baselines_dense baselines_sbr baselines_octree baselines_gigavoxels baselines_block444 baselines_openvdb
  baselines_netcdf4 baselines_zstd baselines_xz baselines_quadstack baselines_formats baselines_vdb PROPERTIES LABELS baselines)

# Writes the OpenVDB-API files the CLI tests read (tests/cli).
add_executable(qs_make_vdb_testdata make_vdb_testdata.cpp)
target_link_libraries(qs_make_vdb_testdata PRIVATE qs_vdb_fixtures)
qs_apply_options(qs_make_vdb_testdata)

# The size / build time / query time table of every representation (not a test).
add_executable(qs_measure_baselines measure_baselines.cpp)
target_include_directories(qs_measure_baselines PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR}/bench/include)
target_link_libraries(qs_measure_baselines PRIVATE qsconvert CLI11::CLI11)
qs_apply_options(qs_measure_baselines)
