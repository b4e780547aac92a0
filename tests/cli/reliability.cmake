# Hostile inputs and interrupted writes (included by tests/cli/CMakeLists.txt): every
# case exits 2 with one line naming the problem, loses no file and leaves no temporary
# file; the bombs finish within their TIMEOUT (they ran for minutes or aborted before).
set(R ${D}/rel)
set(RB ${CMAKE_CURRENT_BINARY_DIR}/rel)  # inputs written at configure time
file(MAKE_DIRECTORY ${RB})
file(WRITE ${RB}/nodata_overflow.raw.json "{\"dims\": [37, 29, 24], \"type\": \"u8\", \"nodata\": 1e400}\n")
file(WRITE ${RB}/voxel_overflow.raw.json "{\"dims\": [37, 29, 24], \"type\": \"u8\", \"voxel_size\": [1, 1, 1e999]}\n")
file(WRITE ${RB}/attr_range.raw.json "{\"dims\": [37, 29, 24], \"type\": \"u8\", \"attributes\": [{\"value\": 99999}]}\n")
file(WRITE ${RB}/tf_overflow.json "{\"attributes\": [{\"value\": 1, \"opacity\": 1e400}]}\n")

add_test(NAME cli_rel_setup COMMAND ${CMAKE_COMMAND} -E make_directory ${R})
add_test(NAME cli_rel_inputs COMMAND ${CMAKE_COMMAND} -E copy ${D}/layered.raw ${RB}/nodata_overflow.raw)
add_test(NAME cli_rel_inputs2 COMMAND ${CMAKE_COMMAND} -E copy ${D}/layered.raw ${RB}/voxel_overflow.raw)
add_test(NAME cli_rel_inputs3 COMMAND ${CMAKE_COMMAND} -E copy ${D}/layered.raw ${RB}/attr_range.raw)
add_test(NAME cli_rel_inputs4 COMMAND ${CMAKE_COMMAND} -E copy ${D}/layered.qs ${R}/geo_nan.qs)
add_test(NAME cli_rel_inputs5 COMMAND ${CMAKE_COMMAND} -E copy ${D}/layered.qs ${R}/same.qs)
add_test(NAME cli_rel_bombs COMMAND qs_make_testdata --bomb ${R}/bomb.qs)
add_test(NAME cli_rel_bombs2 COMMAND qs_make_testdata --bomb-constant ${R}/bomb_constant.qs)
set_tests_properties(cli_rel_setup PROPERTIES FIXTURES_SETUP cli_rel_dir FIXTURES_REQUIRED cli_data)
set_tests_properties(cli_rel_inputs cli_rel_inputs2 cli_rel_inputs3 cli_rel_inputs4 cli_rel_inputs5 cli_rel_bombs
                     cli_rel_bombs2 PROPERTIES FIXTURES_SETUP cli_rel FIXTURES_REQUIRED "cli_data;cli_rel_dir")
set_tests_properties(cli_rel_setup cli_rel_inputs cli_rel_inputs2 cli_rel_inputs3 cli_rel_inputs4 cli_rel_inputs5
                     cli_rel_bombs cli_rel_bombs2 PROPERTIES LABELS "cli;reliability")

# qs_rel_fail(NAME REGEX OUTPUT COMMAND...): exit 2, REGEX matched, OUTPUT not created.
function(qs_rel_fail name regex output)
  add_test(NAME cli_rel_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=2 "-DREGEX=${regex}"
           -DNOFILE=${output} -P ${EXPECT})
  set_tests_properties(cli_rel_${name} PROPERTIES LABELS "cli;reliability" FIXTURES_REQUIRED "cli_data;cli_rel"
                       TIMEOUT 60)
endfunction()

# JSON numbers beyond a double: nlohmann's out_of_range, once an abort.
qs_rel_fail(sidecar_nodata_overflow "^qs: error: sidecar '.*nodata_overflow.raw.json': .*number overflow" ${R}/o.qs
            ${QS} convert ${RB}/nodata_overflow.raw ${R}/o.qs)
qs_rel_fail(sidecar_voxel_overflow "^qs: error: sidecar '.*voxel_overflow.raw.json': .*number overflow" ${R}/o.qs
            ${QS} convert ${RB}/voxel_overflow.raw ${R}/o.qs)
qs_rel_fail(tf_overflow "^qs: error: .*tf_overflow.json: not valid JSON .*number overflow" ${R}/o.png
            ${QS} render ${D}/layered.qs -o ${R}/o.png --tf ${RB}/tf_overflow.json)
# Values the reader would reject are refused before anything is built or written.
qs_rel_fail(nodata_too_big "^qs: error: --nodata: nodata value 300 does not fit the attribute type u8 \\(0..255\\)"
            ${R}/o.qs ${QS} convert ${D}/nosidecar.raw ${R}/o.qs --dims 37 29 24 --type u8 --nodata 300)
qs_rel_fail(attribute_too_big "^qs: error: sidecar '.*attr_range.raw.json': attribute value 99999 does not fit"
            ${R}/o.qs ${QS} convert ${RB}/attr_range.raw ${R}/o.qs)
set_tests_properties(cli_rel_nodata_too_big PROPERTIES FIXTURES_REQUIRED "cli_data;cli_rel;cli_bad")
# A non-finite georeference is refused and the file stays as it was.
qs_rel_fail(georef_nan_origin "^qs: error: --origin values must be finite numbers" ${R}/none
            ${QS} georef ${R}/geo_nan.qs --origin nan 0 0 --spacing 1 1 1)
qs_rel_fail(georef_inf_origin "^qs: error: --origin values must be finite numbers" ${R}/none
            ${QS} georef ${R}/geo_nan.qs --origin 0 inf 0 --spacing 1 1 1)
qs_rel_fail(georef_nan_rotation "^qs: error: --rotation must be a finite number" ${R}/none
            ${QS} georef ${R}/geo_nan.qs --origin 0 0 0 --spacing 1 1 1 --rotation nan)
qs_rel_fail(georef_inf_spacing "^qs: error: --spacing values must be positive finite numbers" ${R}/none
            ${QS} georef ${R}/geo_nan.qs --origin 0 0 0 --spacing 1 inf 1)
add_test(NAME cli_rel_georef_nan_intact COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/layered.qs ${R}/geo_nan.qs)
set_tests_properties(cli_rel_georef_nan_intact PROPERTIES LABELS "cli;reliability" FIXTURES_REQUIRED "cli_data;cli_rel"
                     DEPENDS "cli_rel_georef_nan_origin;cli_rel_georef_inf_origin;cli_rel_georef_nan_rotation;cli_rel_georef_inf_spacing")
# The output is the input.
qs_rel_fail(convert_same_file "^qs: error: output '.*same.qs' is the input file" ${R}/none
            ${QS} convert ${R}/same.qs ${R}/same.qs)
qs_rel_fail(convert_same_file_spelled "^qs: error: output '.*same.qs' is the input file" ${R}/none
            ${QS} convert ${R}/same.qs ${R}/../rel/./same.qs)
add_test(NAME cli_rel_same_intact COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/layered.qs ${R}/same.qs)
set_tests_properties(cli_rel_same_intact PROPERTIES LABELS "cli;reliability" FIXTURES_REQUIRED "cli_data;cli_rel"
                     DEPENDS "cli_rel_convert_same_file;cli_rel_convert_same_file_spelled")
# A NetCDF-4 file of a few KB declaring 10^15 values (was: std::bad_alloc, abort).
qs_rel_fail(netcdf_huge_dims "^qs: error: variable 'v' \\(z, y, x\\) of '.*huge.nc' declares 100000 x 100000 x 100000 values"
            ${R}/huge.qs ${QS} convert ${D}/huge.nc ${R}/huge.qs)
set_tests_properties(cli_rel_netcdf_huge_dims PROPERTIES FIXTURES_REQUIRED "cli_data;cli_rel;cli_nc_files" TIMEOUT 20)

# Bombs: a few hundred bytes declaring 2^36 columns; full validation is bounded by the
# file's content (was: 17 CPU-minutes).
function(qs_rel_ok name regex)
  add_test(NAME cli_rel_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=0 "-DREGEX=${regex}" -P ${EXPECT})
  set_tests_properties(cli_rel_${name} PROPERTIES LABELS "cli;reliability" FIXTURES_REQUIRED "cli_data;cli_rel"
                       TIMEOUT 20)
endfunction()
qs_rel_ok(bomb_validate ": OK" ${QS} validate ${R}/bomb.qs)
qs_rel_ok(bomb_constant_validate ": OK" ${QS} validate ${R}/bomb_constant.qs)
qs_rel_ok(bomb_info "262144x262144x67108864 u8" ${QS} info ${R}/bomb.qs)

# FIFOs in place of inputs (was: every command blocked forever).
function(qs_rel_fifo name)
  add_test(NAME cli_rel_fifo_${name} COMMAND ${CMAKE_COMMAND} -DFIFO=${R}/fifo_${name}${QS_FIFO_EXT} "-DCMD=${ARGN}"
           -P ${CMAKE_CURRENT_SOURCE_DIR}/fifo.cmake)
  set_tests_properties(cli_rel_fifo_${name} PROPERTIES LABELS "cli;reliability" FIXTURES_REQUIRED "cli_data;cli_rel"
                       TIMEOUT 60)
endfunction()
set(QS_FIFO_EXT .qs)
qs_rel_fifo(info ${QS} info @)
qs_rel_fifo(validate ${QS} validate @)
qs_rel_fifo(sample ${QS} sample @ 0 0 0)
qs_rel_fifo(decode ${QS} decode @ ${R}/fifo.raw)
qs_rel_fifo(render ${QS} render @ -o ${R}/fifo.png)
qs_rel_fifo(georef ${QS} georef @ --epsg 28992)
set(QS_FIFO_EXT .raw)
qs_rel_fifo(convert_raw ${QS} convert @ ${R}/fifo.qs --dims 2 2 2 --type u8)
set(QS_FIFO_EXT .nc)
qs_rel_fifo(convert_nc ${QS} convert @ ${R}/fifo.qs)
set(QS_FIFO_EXT .vdb)
qs_rel_fifo(convert_vdb ${QS} convert @ ${R}/fifo.qs)

# SIGINT and SIGTERM during a write: the temporary file is removed and the process dies
# of the signal (was: .OUT.tmp.XXXXXX left behind).
foreach(sig INT TERM)
  if(sig STREQUAL "INT")
    set(status 130)
  else()
    set(status 143)
  endif()
  add_test(NAME cli_rel_signal_${sig} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/signal_cleanup.sh ${QS} ${R}/sig_${sig}
           ${sig} ${status})
  set_tests_properties(cli_rel_signal_${sig} PROPERTIES LABELS "cli;reliability" FIXTURES_REQUIRED "cli_data;cli_rel"
                       TIMEOUT 60)
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/sanitized.cmake)
