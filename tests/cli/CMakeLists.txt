# CLI tests through CTest (GeographicLib style): exit codes and output patterns.
add_executable(qs_make_testdata make_testdata.cpp)
target_include_directories(qs_make_testdata PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(qs_make_testdata PRIVATE qsconvert)

set(D ${CMAKE_CURRENT_BINARY_DIR}/data)
set(QS $<TARGET_FILE:qs>)
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake)

# qs_cli_test(NAME RC REGEX COMMAND...)
function(qs_cli_test name rc regex)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=${rc} "-DREGEX=${regex}" -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS cli FIXTURES_REQUIRED cli_data)
endfunction()

add_test(NAME cli_setup COMMAND ${CMAKE_COMMAND} -E make_directory ${D})
add_test(NAME cli_make_data COMMAND qs_make_testdata ${D}/layered.raw)
add_test(NAME cli_convert_setup COMMAND qs convert ${D}/layered.raw ${D}/layered.qs)
set_tests_properties(cli_setup PROPERTIES FIXTURES_SETUP cli_dir)
set_tests_properties(cli_make_data PROPERTIES FIXTURES_SETUP cli_raw FIXTURES_REQUIRED cli_dir)
set_tests_properties(cli_convert_setup PROPERTIES FIXTURES_SETUP cli_data FIXTURES_REQUIRED cli_raw
                     PASS_REGULAR_EXPRESSION "wrote .*layered.qs")

qs_cli_test(help 0 "convert" ${QS} --help)
qs_cli_test(convert_help 0 "--dims" ${QS} convert --help)
qs_cli_test(convert_verbose 0 "intervals: .*bpv" ${QS} convert -v ${D}/layered.raw ${D}/verbose.qs)
qs_cli_test(info 0 "volume: 37x29x24 u8" ${QS} info ${D}/layered.qs)
qs_cli_test(info_json 0 "\"bpv_file\"" ${QS} info --json ${D}/layered.qs)
qs_cli_test(sample 0 "^[0-9]+" ${QS} sample ${D}/layered.qs 3 4 5)
qs_cli_test(column 0 "value +bottom +top" ${QS} column ${D}/layered.qs 10 7)
qs_cli_test(validate 0 "OK" ${QS} validate ${D}/layered.qs)
qs_cli_test(decode 0 "wrote" ${QS} decode ${D}/layered.qs ${D}/decoded.raw)
add_test(NAME cli_roundtrip_bytes COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/layered.raw ${D}/decoded.raw)
set_tests_properties(cli_roundtrip_bytes PROPERTIES LABELS cli DEPENDS cli_decode FIXTURES_REQUIRED cli_data)

# Bad input: one line naming the problem, exit code 2, and the output not created.
# qs_cli_fail(NAME REGEX OUTPUT COMMAND...)
function(qs_cli_fail name regex output)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=2 "-DREGEX=${regex}" -DNOFILE=${output}
           -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS cli FIXTURES_REQUIRED "cli_data;cli_bad")
endfunction()
add_test(NAME cli_bad_inputs COMMAND ${CMAKE_COMMAND} -E copy ${D}/layered.raw ${D}/nosidecar.raw)
add_test(NAME cli_bad_notqs COMMAND ${CMAKE_COMMAND} -E copy ${D}/layered.raw.json ${D}/notqs.qs)
set_tests_properties(cli_bad_inputs cli_bad_notqs PROPERTIES FIXTURES_SETUP cli_bad FIXTURES_REQUIRED cli_data)

qs_cli_fail(missing_input "does not exist" ${D}/nope.qs ${QS} convert ${D}/nope.raw ${D}/nope.qs)
qs_cli_fail(no_sidecar "no sidecar" ${D}/ns.qs ${QS} convert ${D}/nosidecar.raw ${D}/ns.qs)
qs_cli_fail(size_mismatch "needs 51504" ${D}/bad1.qs ${QS} convert ${D}/nosidecar.raw ${D}/bad1.qs --dims 37 29 24 --type u16)
qs_cli_fail(zero_dims "at least 1" ${D}/bad2.qs ${QS} convert ${D}/nosidecar.raw ${D}/bad2.qs --dims 0 29 24 --type u8)
qs_cli_fail(unknown_type "unknown attribute type" ${D}/bad3.qs ${QS} convert ${D}/nosidecar.raw ${D}/bad3.qs --dims 37 29 24 --type f32)
qs_cli_fail(bad_output "unsupported output format" ${D}/out.xyz ${QS} convert ${D}/layered.raw ${D}/out.xyz)
qs_cli_fail(sample_outside "outside the volume" ${D}/none ${QS} sample ${D}/layered.qs 37 0 0)
qs_cli_fail(not_a_qs "not a QuadStack file" ${D}/none ${QS} info ${D}/notqs.qs)
qs_cli_fail(bad_triple "triples" ${D}/none ${QS} sample ${D}/layered.qs 1 2)
add_test(NAME cli_validate_garbage COMMAND ${CMAKE_COMMAND} "-DCMD=${QS};validate;${D}/notqs.qs" -DRC=1 -DREGEX=INVALID
         -P ${EXPECT})
set_tests_properties(cli_validate_garbage PROPERTIES LABELS cli FIXTURES_REQUIRED "cli_data;cli_bad")

# Georeferencing and world-coordinate queries.
add_test(NAME cli_geo_copy COMMAND ${CMAKE_COMMAND} -E copy ${D}/layered.qs ${D}/geo.qs)
add_test(NAME cli_geo_set COMMAND ${QS} georef ${D}/geo.qs --epsg 28992 --origin 120000 480000 -12 --spacing 100 100 0.5
         --datum NAP)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/points.csv "id,x,y\nA,120150,480250\nB,0,0\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad.wkt "PROJCS[\"broken\"\n")
set_tests_properties(cli_geo_copy PROPERTIES FIXTURES_SETUP cli_geo_a FIXTURES_REQUIRED cli_data)
set_tests_properties(cli_geo_set PROPERTIES FIXTURES_SETUP cli_geo FIXTURES_REQUIRED cli_geo_a
                     PASS_REGULAR_EXPRESSION "updated the georeference")
function(qs_geo_test name rc regex)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=${rc} "-DREGEX=${regex}" -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;geo" FIXTURES_REQUIRED cli_geo)
endfunction()
qs_geo_test(georef_show 0 "EPSG:28992, Amersfoort / RD New.*datum NAP" ${QS} georef ${D}/geo.qs)
qs_geo_test(georef_none 0 "no georeference" ${QS} georef ${D}/layered.qs)
qs_geo_test(sample_world 0 "voxel 1 2 3" ${QS} sample ${D}/geo.qs --world 120150 480250 -10.4)
qs_geo_test(sample_lonlat 0 "voxel 1 2 3" ${QS} sample ${D}/geo.qs --lonlat 4.8762 52.3092 -10.4)
qs_geo_test(borehole_table 0 "voxel column \\(1, 2\\), elevation in NAP" ${QS} borehole ${D}/geo.qs --world 120150 480250)
qs_geo_test(borehole_json 0 "\"intervals\"" ${QS} borehole ${D}/geo.qs --world 120150 480250 --json)
qs_geo_test(borehole_csv 0 "id,x,y,value,name,top_elevation,bottom_elevation,thickness" ${QS} borehole ${D}/geo.qs
            --world 120150 480250 --csv)
qs_geo_test(borehole_batch 0 "B,0.000,0.000,,,,,.*warning: point B: .*outside" ${QS} borehole ${D}/geo.qs --points
            ${CMAKE_CURRENT_BINARY_DIR}/points.csv --csv)
qs_geo_test(borehole_outside 2 "outside the model's footprint" ${QS} borehole ${D}/geo.qs --world 0 0)
qs_geo_test(sample_world_outside 2 "outside the model" ${QS} sample ${D}/geo.qs --world 120150 480250 100)
qs_geo_test(sample_world_nogeoref 2 "no georeference" ${QS} sample ${D}/layered.qs --world 1 2 3)
qs_geo_test(georef_bad_wkt 2 "malformed WKT" ${QS} georef ${D}/geo.qs --wkt ${CMAKE_CURRENT_BINARY_DIR}/bad.wkt)
qs_geo_test(georef_bad_epsg 2 "unknown CRS EPSG:999999" ${QS} georef ${D}/geo.qs --epsg 999999)
qs_geo_test(georef_bad_spacing 2 "positive" ${QS} georef ${D}/geo.qs --spacing 0 1 1)
