# The CLI tests that read .qs files, once more under AddressSanitizer and
# UndefinedBehaviorSanitizer (included by reliability.cmake). qs_asan is the qs tool with
# only the commands that read .qs files (info, sample, column, decode, validate, georef,
# borehole: -DQS_CLI_CORE), compiled with libqs, the raw writer and the CSV point tables
# (borehole --points, through GDAL) at -O1 without debug info, so that the extra build
# stays small; it runs the CLI cases below, the hostile inputs of reliability.cmake and
# every golden vector through `qs validate`.
if(NOT QS_CLI_SANITIZED_TESTS)  # tests/CMakeLists.txt
  return()
endif()
find_package(CLI11 CONFIG REQUIRED)
find_package(PROJ CONFIG REQUIRED)
find_package(GeographicLib REQUIRED)  # cmake/FindGeographicLib.cmake
find_package(GDAL CONFIG REQUIRED)    # borehole --points reads CSV through GDAL (converters/gis/points.cpp)
# libqs and its georeferencing target (qsgeo: the same folder): the file code from the
# shared sanitized objects (qs_libqs_asan, tests/CMakeLists.txt), the rest compiled here.
get_target_property(qs_asan_libqs quadstack SOURCES)
get_target_property(qs_asan_geo qsgeo SOURCES)
list(APPEND qs_asan_libqs ${qs_asan_geo})
get_target_property(qs_asan_libqs_dir quadstack SOURCE_DIR)
list(TRANSFORM qs_asan_libqs PREPEND ${qs_asan_libqs_dir}/)
list(REMOVE_ITEM qs_asan_libqs ${QS_LIBQS_SOURCES})
set(qs_cli_dir ${PROJECT_SOURCE_DIR}/converters/cli)
add_executable(qs_asan ${qs_asan_libqs} ${PROJECT_SOURCE_DIR}/converters/raw/raw.cpp
  ${qs_cli_dir}/main.cpp ${qs_cli_dir}/cli.cpp ${qs_cli_dir}/report.cpp ${qs_cli_dir}/world.cpp
  ${qs_cli_dir}/cmd_info.cpp ${qs_cli_dir}/cmd_query.cpp ${qs_cli_dir}/cmd_decode.cpp
  ${qs_cli_dir}/cmd_validate.cpp ${qs_cli_dir}/cmd_georef.cpp ${qs_cli_dir}/progress.cpp
  ${PROJECT_SOURCE_DIR}/converters/common/atomic_file.cpp ${PROJECT_SOURCE_DIR}/converters/gis/points.cpp)
target_include_directories(qs_asan PRIVATE $<TARGET_PROPERTY:quadstack,INCLUDE_DIRECTORIES>
                           ${PROJECT_SOURCE_DIR}/converters/include)
target_compile_definitions(qs_asan PRIVATE QS_CLI_CORE QS_HAVE_GIS=1)  # GIS: the CSV points above
target_link_libraries(qs_asan PRIVATE qs_libqs_asan Threads::Threads PkgConfig::XXHASH PkgConfig::LZMA PROJ::proj GeographicLib::GeographicLib
                      CLI11::CLI11 nlohmann_json::nlohmann_json GDAL::GDAL)
target_compile_options(qs_asan PRIVATE -Wno-missing-field-initializers)  # the sanitizer flags: qs_libqs_asan
# As in the qs target: the CLI's units share one precompiled CLI11 + nlohmann/json and are
# compiled five to a translation unit (two unity groups, one per core), which more than
# halves this target's build; libqs's own files stay one unit each.
target_precompile_headers(qs_asan PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp>)
qs_ccache_pch_launcher(qs_asan)
set_source_files_properties(${qs_asan_libqs} TARGET_DIRECTORY qs_asan PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
set_target_properties(qs_asan PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(${qs_cli_dir}/main.cpp ${qs_cli_dir}/cli.cpp ${qs_cli_dir}/report.cpp
  ${qs_cli_dir}/world.cpp ${qs_cli_dir}/progress.cpp TARGET_DIRECTORY qs_asan PROPERTIES UNITY_GROUP cli_a)
set_source_files_properties(${qs_cli_dir}/cmd_info.cpp ${qs_cli_dir}/cmd_query.cpp ${qs_cli_dir}/cmd_decode.cpp
  ${qs_cli_dir}/cmd_validate.cpp ${qs_cli_dir}/cmd_georef.cpp TARGET_DIRECTORY qs_asan PROPERTIES UNITY_GROUP cli_b)

set(QSA $<TARGET_FILE:qs_asan>)
set(qs_asan_env "ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1" "UBSAN_OPTIONS=print_stacktrace=1")
# qs_asan_test(NAME RC REGEX FIXTURES COMMAND...)
function(qs_asan_test name rc regex fixtures)
  add_test(NAME sanitized_cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=${rc} "-DREGEX=${regex}"
           -P ${EXPECT})
  set_tests_properties(sanitized_cli_${name} PROPERTIES LABELS "cli;sanitize" FIXTURES_REQUIRED "${fixtures}"
                       ENVIRONMENT "${qs_asan_env}" TIMEOUT 120)
endfunction()
qs_asan_test(info 0 "volume: 37x29x24 u8" cli_data ${QSA} info ${D}/layered.qs)
qs_asan_test(info_json 0 "\"bpv_file\"" cli_data ${QSA} info --json ${D}/layered.qs)
qs_asan_test(sample 0 "^[0-9]+" cli_data ${QSA} sample ${D}/layered.qs 3 4 5)
qs_asan_test(sample_outside 2 "outside the volume" cli_data ${QSA} sample ${D}/layered.qs 37 0 0)
qs_asan_test(column 0 "value +bottom +top" cli_data ${QSA} column ${D}/layered.qs 10 7)
qs_asan_test(validate 0 "OK" cli_data ${QSA} validate ${D}/layered.qs)
qs_asan_test(decode 0 "wrote" cli_data ${QSA} decode ${D}/layered.qs ${D}/asan_decoded.raw)
qs_asan_test(not_a_qs 2 "not a QuadStack file" "cli_data;cli_bad" ${QSA} info ${D}/notqs.qs)
qs_asan_test(georef_show 0 "EPSG:28992" cli_geo ${QSA} georef ${D}/geo.qs)
qs_asan_test(borehole 0 "voxel column \\(1, 2\\)" cli_geo ${QSA} borehole ${D}/geo.qs --world 120150 480250)
qs_asan_test(sample_world 0 "voxel 1 2 3" cli_geo ${QSA} sample ${D}/geo.qs --world 120150 480250 -10.4)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/points_semicolon.csv "Name;Easting;Northing\n\"A\";120150,0;\"480250,0\"\n")
qs_asan_test(borehole_points_semicolon 0 "A,120150.000,480250.000,[0-9]+," cli_geo ${QSA} borehole ${D}/geo.qs
             --points ${CMAKE_CURRENT_BINARY_DIR}/points_semicolon.csv --csv)
qs_asan_test(georef_nan 2 "--origin values must be finite numbers" "cli_data;cli_rel" ${QSA} georef ${R}/geo_nan.qs
             --origin nan 0 0 --spacing 1 1 1)
qs_asan_test(bomb_validate 0 ": OK" "cli_data;cli_rel" ${QSA} validate ${R}/bomb.qs)
qs_asan_test(bomb_constant_validate 0 ": OK" "cli_data;cli_rel" ${QSA} validate ${R}/bomb_constant.qs)
qs_asan_test(bomb_sample 0 "^7" "cli_data;cli_rel" ${QSA} sample ${R}/bomb.qs 262143 262143 67108863)
set_tests_properties(sanitized_cli_bomb_validate sanitized_cli_bomb_constant_validate PROPERTIES TIMEOUT 60)
foreach(cmd info validate)
  add_test(NAME sanitized_cli_fifo_${cmd} COMMAND ${CMAKE_COMMAND} -DFIFO=${R}/asan_fifo_${cmd}.qs
           "-DCMD=${QSA};${cmd};@" -P ${CMAKE_CURRENT_SOURCE_DIR}/fifo.cmake)
  set_tests_properties(sanitized_cli_fifo_${cmd} PROPERTIES LABELS "cli;sanitize" FIXTURES_REQUIRED "cli_data;cli_rel"
                       ENVIRONMENT "${qs_asan_env}" TIMEOUT 60)
endforeach()
# Every golden vector: `qs validate` exits 0 on the valid ones and 1 on the invalid ones,
# with no sanitizer report (which aborts with another code).
add_test(NAME sanitized_cli_vectors COMMAND ${CMAKE_COMMAND} -DQS=${QSA}
         -DVECTORS=${PROJECT_SOURCE_DIR}/format-spec/vectors -P ${CMAKE_CURRENT_SOURCE_DIR}/sanitized_vectors.cmake)
set_tests_properties(sanitized_cli_vectors PROPERTIES LABELS "cli;sanitize;format" ENVIRONMENT "${qs_asan_env}"
                     TIMEOUT 300)
