# Heightfield codecs, lossy builds and mipmaps: unit tests and CLI tests.
add_executable(qs_codec_tests
  test_codec.cpp
  test_brick_codec.cpp
  test_lossy.cpp
  test_mipmap.cpp
  test_end_to_end.cpp
)
target_include_directories(qs_codec_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(qs_codec_tests PRIVATE QuadStack::qs GTest::gtest GTest::gtest_main)
qs_apply_options(qs_codec_tests)
gtest_discover_tests(qs_codec_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "codec;quick")

# CLI: codec flags, lossy flags, the Table 2 breakdown (same checks as tests/cli).
set(D ${CMAKE_CURRENT_BINARY_DIR}/data)
set(QS $<TARGET_FILE:qs>)
set(EXPECT ${CMAKE_SOURCE_DIR}/tests/cli/expect.cmake)

add_test(NAME cli_codec_setup COMMAND ${CMAKE_COMMAND} -E make_directory ${D})
add_test(NAME cli_codec_data COMMAND qs_make_testdata ${D}/layered.raw)
set_tests_properties(cli_codec_setup PROPERTIES FIXTURES_SETUP codec_dir)
set_tests_properties(cli_codec_data PROPERTIES FIXTURES_SETUP codec_raw FIXTURES_REQUIRED codec_dir)

function(qs_codec_cli name rc regex)
  add_test(NAME cli_codec_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=${rc} "-DREGEX=${regex}" -P ${EXPECT})
  set_tests_properties(cli_codec_${name} PROPERTIES LABELS "cli;codec" FIXTURES_REQUIRED codec_raw)
endfunction()

# Forced codecs round-trip byte for byte; the lossy file validates and says it is lossy.
foreach(c "block;4" "block;8" "block;16" "raw;0")
  list(GET c 0 codec)
  list(GET c 1 block)
  set(args --codec ${codec})
  if(NOT block STREQUAL "0")
    list(APPEND args --block ${block})
  endif()
  set(n ${codec}${block})
  qs_codec_cli(convert_${n} 0 "wrote .*bpv" ${QS} convert ${D}/layered.raw ${D}/${n}.qs ${args})
  set_tests_properties(cli_codec_convert_${n} PROPERTIES FIXTURES_SETUP codec_${n})
  qs_codec_cli(decode_${n} 0 "wrote" ${QS} decode ${D}/${n}.qs ${D}/${n}.raw)
  set_tests_properties(cli_codec_decode_${n} PROPERTIES FIXTURES_REQUIRED "codec_raw;codec_${n}" FIXTURES_SETUP codec_${n}_raw)
  add_test(NAME cli_codec_same_${n} COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/layered.raw ${D}/${n}.raw)
  set_tests_properties(cli_codec_same_${n} PROPERTIES LABELS "cli;codec" FIXTURES_REQUIRED codec_${n}_raw)
endforeach()

qs_codec_cli(info_breakdown 0 "memory breakdown.*tree \\+ attributes.*heightfields raw.*heightfields stored.*block headers.*mipmaps.*total"
             ${QS} info ${D}/block8.qs)
set_tests_properties(cli_codec_info_breakdown PROPERTIES FIXTURES_REQUIRED "codec_raw;codec_block8")
qs_codec_cli(info_json 0 "\"breakdown\".*\"heightfields_raw\"" ${QS} info --json ${D}/block8.qs)
set_tests_properties(cli_codec_info_json PROPERTIES FIXTURES_REQUIRED "codec_raw;codec_block8")
qs_codec_cli(lossy 0 "lossy: .*voxel error max [0-9]+,.*PSNR.*wrote .*lossy"
             ${QS} convert -v --max-error 2 --min-thickness 2 ${D}/layered.raw ${D}/lossy.qs)
set_tests_properties(cli_codec_lossy PROPERTIES FIXTURES_SETUP codec_lossy)
qs_codec_cli(lossy_validate 0 "OK" ${QS} validate ${D}/lossy.qs)
set_tests_properties(cli_codec_lossy_validate PROPERTIES FIXTURES_REQUIRED "codec_raw;codec_lossy")
qs_codec_cli(no_mipmaps 0 "wrote .*bpv\\)" ${QS} convert --no-mipmaps ${D}/layered.raw ${D}/nomips.qs)
qs_codec_cli(bad_block 2 "--block must be 4, 8 or 16" ${QS} convert ${D}/layered.raw ${D}/bad.qs --block 5)
qs_codec_cli(bad_codec 2 "--codec must be" ${QS} convert ${D}/layered.raw ${D}/bad.qs --codec zstd)
qs_codec_cli(raw_with_block 2 "--block applies to the block codec" ${QS} convert ${D}/layered.raw ${D}/bad.qs --codec raw
             --block 8)
qs_codec_cli(convert_help 0 "--max-error.*--min-thickness.*--attr-tolerance" ${QS} convert --help)
