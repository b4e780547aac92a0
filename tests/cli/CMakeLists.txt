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

# qs validate and qs info on the golden files of format-spec/vectors.
set(V ${PROJECT_SOURCE_DIR}/format-spec/vectors)
function(qs_vector_test name rc regex)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=${rc} "-DREGEX=${regex}" -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;format")
endfunction()
qs_vector_test(validate_vector 0 "OK" ${QS} validate ${V}/layered_37x29x24_u8_optional.qs)
qs_vector_test(validate_vector_minor_1_1 0 "OK" ${QS} validate ${V}/minor_1_1_extensions_20x12x10_u8.qs)
qs_vector_test(validate_vector_tree_cycle 1 "INVALID: tree-cycle \\(11\\)" ${QS} validate ${V}/invalid/tree_cycle_self.qs)
qs_vector_test(validate_vector_tops 1 "INVALID: invariant-violation \\(10\\): column" ${QS} validate
               ${V}/invalid/tops_decreasing.qs)
qs_vector_test(validate_vector_checksum 1 "INVALID: checksum-mismatch \\(6\\)" ${QS} validate
               ${V}/invalid/section_checksum_mismatch.qs)
qs_vector_test(validate_vector_truncated 1 "INVALID: truncated \\(5\\)" ${QS} validate ${V}/invalid/truncated_section.qs)
qs_vector_test(info_vector_json 0 "\"id\": \"GEOR\"" ${QS} info --json ${V}/layered_37x29x24_u8_optional.qs)
qs_vector_test(info_vector_unknown_section 0 "XTRA optional" ${QS} info ${V}/unknown_optional_section_16x16x16_u8.qs)
