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
# Storage: the default .qs is compact (format 1.1, LZMA2 sections), --storage mapped the 1.0
# arrays; both decode to the input; qs info says which.
qs_cli_test(info_compact 0 "format 1.1.*HDAT required .*LZMA2, [0-9]+ bytes decompressed.*storage: compact"
            ${QS} info ${D}/layered.qs)
qs_cli_test(info_compact_json 0 "\"storage\": \"compact\"" ${QS} info --json ${D}/layered.qs)
qs_cli_test(convert_mapped 0 "wrote .*mapped.qs" ${QS} convert ${D}/layered.raw ${D}/mapped.qs --storage mapped)
qs_cli_test(info_mapped 0 "format 1.0" ${QS} info ${D}/mapped.qs)
set_tests_properties(cli_info_mapped PROPERTIES DEPENDS cli_convert_mapped)
qs_cli_test(decode_mapped 0 "wrote" ${QS} decode ${D}/mapped.qs ${D}/decoded_mapped.raw)
set_tests_properties(cli_decode_mapped PROPERTIES DEPENDS cli_convert_mapped)
add_test(NAME cli_roundtrip_mapped COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/layered.raw ${D}/decoded_mapped.raw)
set_tests_properties(cli_roundtrip_mapped PROPERTIES LABELS cli DEPENDS cli_decode_mapped FIXTURES_REQUIRED cli_data)
# A command whose feature this build lacks (cmake/QuadStackFeatures.cmake): one line that
# names the feature and exit code 2, whatever follows it (--help too). The build with
# every feature off runs the same checks (tests/consumer/run.cmake).
if(NOT QS_HAVE_GIS)
  qs_cli_test(absent_surface 2 "qs: error: qs surface needs the GIS feature; this qs was built without"
              ${QS} surface ${D}/layered.qs --unit 1 --out ${D}/absent.asc)
  qs_cli_test(absent_mesh 2 "qs: error: qs mesh needs the GIS feature" ${QS} mesh --help)
endif()
if(NOT QS_HAVE_GL)
  qs_cli_test(absent_view 2 "qs: error: qs view needs the GL feature" ${QS} view ${D}/layered.qs)
endif()

# `ctest -L quick`: the unit tests and these CLI cases (ctest adds their fixtures' setup).
set_property(TEST cli_help cli_info cli_info_json cli_validate cli_decode cli_roundtrip_bytes APPEND PROPERTY LABELS quick)

# Tiled build, re-encoding a .qs, streamed decode in small bands, progress on demand:
# each decodes back to the original bytes.
add_test(NAME cli_tiled_build COMMAND ${QS} convert ${D}/layered.raw ${D}/tiled.qs --tile 16 --workers 3)
add_test(NAME cli_tiled_build1 COMMAND ${QS} convert ${D}/layered.raw ${D}/tiled1.qs --tile 16 --workers 1 --threads 1)
add_test(NAME cli_tiled_qs_build COMMAND ${QS} convert ${D}/layered.qs ${D}/tiled2.qs --tile 16)
add_test(NAME cli_reencode COMMAND ${QS} convert ${D}/layered.qs ${D}/reenc.qs --no-mipmaps --codec raw)
set_tests_properties(cli_tiled_build cli_tiled_build1 PROPERTIES ENVIRONMENT SOURCE_DATE_EPOCH=1700000000)
add_test(NAME cli_tiled_decode COMMAND ${QS} decode ${D}/tiled.qs ${D}/tiled.raw --band-mb 0)
add_test(NAME cli_tiled_qs_decode COMMAND ${QS} decode ${D}/tiled2.qs ${D}/tiled2.raw)
add_test(NAME cli_reencode_decode COMMAND ${QS} decode ${D}/reenc.qs ${D}/reenc.raw)
set_tests_properties(cli_tiled_build cli_tiled_build1 cli_tiled_qs_build cli_reencode PROPERTIES LABELS cli
                     FIXTURES_REQUIRED cli_data FIXTURES_SETUP cli_tiled)
set_tests_properties(cli_tiled_decode cli_tiled_qs_decode cli_reencode_decode PROPERTIES LABELS cli
                     FIXTURES_REQUIRED cli_tiled FIXTURES_SETUP cli_tiled_raw)
add_test(NAME cli_tiled_bytes COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/layered.raw ${D}/tiled.raw)
add_test(NAME cli_tiled_qs_bytes COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/layered.raw ${D}/tiled2.raw)
add_test(NAME cli_tiled_same_bytes COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/tiled.qs ${D}/tiled1.qs)
add_test(NAME cli_reencode_bytes COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/layered.raw ${D}/reenc.raw)
set_tests_properties(cli_tiled_bytes cli_tiled_qs_bytes cli_reencode_bytes PROPERTIES LABELS cli
                     FIXTURES_REQUIRED cli_tiled_raw)
set_tests_properties(cli_tiled_same_bytes PROPERTIES LABELS cli FIXTURES_REQUIRED cli_tiled)
qs_cli_test(validate_tiled 0 "OK" ${QS} validate ${D}/tiled.qs)
set_tests_properties(cli_validate_tiled PROPERTIES FIXTURES_REQUIRED "cli_data;cli_tiled")
qs_cli_test(decode_progress 0 "decode +100% \\[#+\\] .*voxels/s in" ${QS} decode --progress ${D}/layered.qs ${D}/progress.raw)
qs_cli_test(convert_no_progress 0 "^wrote [^\r]*$" ${QS} convert --no-progress ${D}/layered.raw ${D}/quiet.qs)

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
qs_cli_fail(bad_storage "--storage must be compact or mapped" ${D}/bad_storage.qs ${QS} convert ${D}/layered.raw ${D}/bad_storage.qs --storage zip)
qs_cli_fail(bad_compression "--compression must be 0 to 9" ${D}/bad_compression.qs ${QS} convert ${D}/layered.raw ${D}/bad_compression.qs --compression 12)
qs_cli_fail(sample_outside "outside the volume" ${D}/none ${QS} sample ${D}/layered.qs 37 0 0)
qs_cli_fail(not_a_qs "not a QuadStack file" ${D}/none ${QS} info ${D}/notqs.qs)
qs_cli_fail(bad_triple "triples" ${D}/none ${QS} sample ${D}/layered.qs 1 2)
qs_cli_fail(tile_not_power_of_two "power of two" ${D}/t.qs ${QS} convert ${D}/layered.raw ${D}/t.qs --tile 24)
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

# Layer surfaces and meshes (qs surface, qs mesh) on the georeferenced fixture.
add_test(NAME cli_gis_rot_copy COMMAND ${CMAKE_COMMAND} -E copy ${D}/geo.qs ${D}/rot.qs)
add_test(NAME cli_gis_rot_set COMMAND ${QS} georef ${D}/rot.qs --rotation 30)
set_tests_properties(cli_gis_rot_copy PROPERTIES FIXTURES_SETUP cli_rot_a FIXTURES_REQUIRED cli_geo)
set_tests_properties(cli_gis_rot_set PROPERTIES FIXTURES_SETUP cli_rot FIXTURES_REQUIRED cli_rot_a)
function(qs_gis_test name rc regex)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=${rc} "-DREGEX=${regex}" -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;gis" FIXTURES_REQUIRED "cli_geo;cli_rot")
endfunction()
function(qs_gis_fail name regex output)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=2 "-DREGEX=${regex}" -DNOFILE=${output}
           -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;gis" FIXTURES_REQUIRED "cli_geo;cli_rot")
endfunction()
qs_gis_test(surface_help 0 "--which" ${QS} surface --help)
qs_gis_test(surface_asc 0 "wrote .*top_1.asc: top of unit 1 \\(unit one\\), 37x29 columns.*EPSG:28992, z = elevation \\(NAP\\)"
            ${QS} surface ${D}/geo.qs --attr 1 -o ${D}/top_1.asc)
qs_gis_test(surface_tif_by_name 0 "bottom of unit 1 \\(unit one\\)" ${QS} surface ${D}/geo.qs --attr "unit one"
            --which bottom -o ${D}/bottom_1.tif)
qs_gis_test(surface_exr_upper 0 "wrote .*top_1.exr" ${QS} surface ${D}/geo.qs --attr 1 --occurrence upper
            -o ${D}/top_1.exr)
qs_gis_test(surface_voxel_units 0 "voxel units" ${QS} surface ${D}/layered.qs --attr 1 -o ${D}/voxel_top.asc)
qs_gis_test(surface_rotated_tif 0 "wrote .*rot.tif" ${QS} surface ${D}/rot.qs --attr 1 -o ${D}/rot.tif)
qs_gis_fail(surface_rotated_asc "cannot hold a rotated grid.*GeoTIFF" ${D}/rot.asc
            ${QS} surface ${D}/rot.qs --attr 1 -o ${D}/rot.asc)
qs_gis_fail(surface_bad_name "no unit named 'nosuch' in the attribute table: unit one \\(1\\)" ${D}/bad_name.asc
            ${QS} surface ${D}/geo.qs --attr nosuch -o ${D}/bad_name.asc)
qs_gis_fail(surface_absent "unit 200 does not occur" ${D}/absent.asc ${QS} surface ${D}/geo.qs --attr 200
            -o ${D}/absent.asc)
qs_gis_fail(surface_bad_format "unsupported grid format '.png'" ${D}/top.png ${QS} surface ${D}/geo.qs --attr 1
            -o ${D}/top.png)
qs_gis_fail(surface_bad_which "--which must be top or bottom" ${D}/which.asc ${QS} surface ${D}/geo.qs --attr 1
            --which middle -o ${D}/which.asc)
qs_gis_test(mesh_help 0 "--max-error" ${QS} mesh --help)
qs_gis_test(mesh_ply 0 "wrote .*top_1.ply: top of unit 1.*triangles \\(full resolution" ${QS} mesh ${D}/geo.qs
            --attr 1 -o ${D}/top_1.ply)
qs_gis_test(mesh_obj_simplified 0 "max vertical error [0-9.e-]+ \\(bound 0.5\\)" ${QS} mesh ${D}/geo.qs --attr 1
            --max-error 0.5 -o ${D}/top_1.obj)
qs_gis_test(mesh_off_solid 0 "wrote .*solid_1.off: solid of unit 1" ${QS} mesh ${D}/geo.qs --attr 1 --solid
            --max-error 0.25 -o ${D}/solid_1.off)
qs_gis_test(mesh_ts 0 "wrote .*top_1.ts: top of unit 1 \\(unit one\\)" ${QS} mesh ${D}/geo.qs --attr 1
            -o ${D}/top_1.ts)
qs_gis_test(mesh_stl_solid 0 "wrote .*solid_1.stl: solid of unit 1.*wrote .*solid_1.prj" ${QS} mesh ${D}/geo.qs
            --attr 1 --solid -o ${D}/solid_1.stl)
qs_gis_fail(mesh_bad_format "unsupported mesh format '.vtk'" ${D}/top.vtk ${QS} mesh ${D}/geo.qs --attr 1
            -o ${D}/top.vtk)
qs_gis_fail(mesh_bad_error "finite number >= 0" ${D}/neg.ply ${QS} mesh ${D}/geo.qs --attr 1 --max-error -1
            -o ${D}/neg.ply)

# NetCDF voxel models (GeoTOP-like, written by qs_make_netcdf): import, export, round trip, errors.
add_executable(qs_make_netcdf make_netcdf.cpp)
target_include_directories(qs_make_netcdf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(qs_make_netcdf PRIVATE netCDF::netcdf)
add_test(NAME cli_nc_make COMMAND qs_make_netcdf ${D})
add_test(NAME cli_nc_import COMMAND ${QS} convert ${D}/geotop.nc ${D}/geotop.qs --var lithok)
add_test(NAME cli_nc_export COMMAND ${QS} convert ${D}/geotop.qs ${D}/geotop_back.nc)
add_test(NAME cli_nc_reimport COMMAND ${QS} convert ${D}/geotop_back.nc ${D}/geotop_again.qs --var lithok)
add_test(NAME cli_nc_decode1 COMMAND ${QS} decode ${D}/geotop.qs ${D}/geotop1.raw)
add_test(NAME cli_nc_decode2 COMMAND ${QS} decode ${D}/geotop_again.qs ${D}/geotop2.raw)
add_test(NAME cli_nc_roundtrip COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/geotop1.raw ${D}/geotop2.raw)
set_tests_properties(cli_nc_make PROPERTIES FIXTURES_SETUP cli_nc_files FIXTURES_REQUIRED cli_dir)
set_tests_properties(cli_nc_import PROPERTIES FIXTURES_SETUP cli_nc FIXTURES_REQUIRED cli_nc_files
                     PASS_REGULAR_EXPRESSION "wrote .*geotop.qs: 12x9x20 u8")
set_tests_properties(cli_nc_export PROPERTIES FIXTURES_SETUP cli_nc_back FIXTURES_REQUIRED cli_nc
                     PASS_REGULAR_EXPRESSION "wrote .*geotop_back.nc: 12x9x20 \\(the layout of the original")
set_tests_properties(cli_nc_reimport PROPERTIES FIXTURES_SETUP cli_nc_again FIXTURES_REQUIRED cli_nc_back)
set_tests_properties(cli_nc_decode1 cli_nc_decode2 PROPERTIES FIXTURES_SETUP cli_nc_raw
                     FIXTURES_REQUIRED "cli_nc;cli_nc_again")
set_tests_properties(cli_nc_roundtrip PROPERTIES FIXTURES_REQUIRED cli_nc_raw)
# The tiled build reads a NetCDF input one tile (hyperslab) at a time: the layered
# volume exported to NetCDF, built back in tiles of 16 columns, decodes to its bytes.
add_test(NAME cli_nc_tiled_export COMMAND ${QS} convert ${D}/layered.qs ${D}/layered.nc)
add_test(NAME cli_nc_tiled COMMAND ${QS} convert ${D}/layered.nc ${D}/layered_nc_tiled.qs --tile 16 --workers 3)
add_test(NAME cli_nc_tiled_decode COMMAND ${QS} decode ${D}/layered_nc_tiled.qs ${D}/layered_nc_tiled.raw)
add_test(NAME cli_nc_tiled_bytes COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/layered.raw ${D}/layered_nc_tiled.raw)
set_tests_properties(cli_nc_tiled_export PROPERTIES FIXTURES_SETUP cli_nc_tiled_in FIXTURES_REQUIRED cli_data)
set_tests_properties(cli_nc_tiled PROPERTIES FIXTURES_SETUP cli_nc_tiled FIXTURES_REQUIRED "cli_data;cli_nc_tiled_in"
                     PASS_REGULAR_EXPRESSION "wrote .*layered_nc_tiled.qs")
set_tests_properties(cli_nc_tiled_decode PROPERTIES FIXTURES_SETUP cli_nc_tiled_raw FIXTURES_REQUIRED cli_nc_tiled)
set_tests_properties(cli_nc_tiled_bytes PROPERTIES FIXTURES_REQUIRED "cli_data;cli_nc_tiled_raw")
set_tests_properties(cli_nc_make cli_nc_import cli_nc_export cli_nc_reimport cli_nc_decode1 cli_nc_decode2
                     cli_nc_roundtrip cli_nc_tiled_export cli_nc_tiled cli_nc_tiled_decode cli_nc_tiled_bytes
                     PROPERTIES LABELS "cli;gis")
function(qs_nc_test name rc regex)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=${rc} "-DREGEX=${regex}" -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;gis" FIXTURES_REQUIRED cli_nc)
endfunction()
function(qs_nc_fail name regex output)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=2 "-DREGEX=${regex}" -DNOFILE=${output}
           -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;gis" FIXTURES_REQUIRED cli_nc)
endfunction()
qs_nc_test(nc_georef 0 "EPSG:28992.*origin \\(corner of voxel 0,0,0\\): 120000.000 480000.000 -10.000.*spacing: 100.000 100.000 0.500"
           ${QS} georef ${D}/geotop.qs)
qs_nc_test(nc_surface_by_name 0 "top of unit 2 \\(klei\\).*EPSG:28992" ${QS} surface ${D}/geotop.qs --attr klei
           -o ${D}/geotop_klei.tif)
qs_nc_test(nc_borehole 0 "veen" ${QS} borehole ${D}/geotop.qs --world 120150 480250)
qs_nc_fail(nc_missing_var "variable 'nope' not found in .*\\(3D variables: lithok, strat\\)" ${D}/nc_missing.qs
           ${QS} convert ${D}/geotop.nc ${D}/nc_missing.qs --var nope)
qs_nc_fail(nc_not_3d "variable 'mask' has 2 dimensions \\(y, x\\); expected 3" ${D}/nc_mask.qs
           ${QS} convert ${D}/geotop.nc ${D}/nc_mask.qs --var mask)
# Without --var every 3D variable on the grid is imported, into one file of two trees.
qs_nc_test(nc_every_variable 0 "wrote .*nc_all.qs: 12x9x20, 2 variables.*lithok: u8, [0-9]+ bytes.*strat: u16, [0-9]+ bytes"
           ${QS} convert ${D}/geotop.nc ${D}/nc_all.qs)

# Several variables on one grid (format 1.1, VARS): a GeoTOP-like model with strat (int16,
# _FillValue, flag_values), lithok (int8, classes inside the units), two float
# probabilities and a variable on another grid.
function(qs_vars_step name fixture required regex)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=0 "-DREGEX=${regex}" -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;gis" FIXTURES_SETUP "${fixture}" FIXTURES_REQUIRED "${required}")
endfunction()
qs_vars_step(vars_import cli_vars cli_nc_files
             "wrote .*vars.qs: 12x9x20, 2 variables.*strat: u16, [0-9]+ bytes.*lithok: u8, [0-9]+ bytes"
             ${QS} convert ${D}/geotop_vars.nc ${D}/vars.qs --var strat,lithok)
qs_vars_step(vars_import_repeated cli_vars_repeated cli_nc_files "wrote .*vars_repeated.qs: 12x9x20, 2 variables"
             ${QS} convert ${D}/geotop_vars.nc ${D}/vars_repeated.qs --var strat --var lithok)
qs_vars_step(vars_strat_only cli_vars_strat cli_nc_files "wrote .*vars_strat.qs: 12x9x20 u16"
             ${QS} convert ${D}/geotop_vars.nc ${D}/vars_strat.qs --var strat)
qs_vars_step(vars_lithok_only cli_vars_lithok cli_nc_files "wrote .*vars_lithok.qs: 12x9x20 u8"
             ${QS} convert ${D}/geotop_vars.nc ${D}/vars_lithok.qs --var lithok)
# One file of strat and lithok is smaller than the two single-variable files together.
add_test(NAME cli_vars_smaller COMMAND ${CMAKE_COMMAND} -DA=${D}/vars.qs -DB=${D}/vars_strat.qs -DC=${D}/vars_lithok.qs
         -P ${CMAKE_CURRENT_SOURCE_DIR}/size_less.cmake)
set_tests_properties(cli_vars_smaller PROPERTIES LABELS "cli;gis" FIXTURES_REQUIRED "cli_vars;cli_vars_strat;cli_vars_lithok")
qs_vars_step(vars_info cli_vars_info cli_vars
             "format 1.1.*variables: 2.*strat +u16 +units - +nodata 65535 +[0-9]+ bytes.*lithok +u8 +units 1 "
             ${QS} info ${D}/vars.qs)
qs_vars_step(vars_info_json cli_vars_info_json cli_vars
             "\"variables\": \\[.*\"bytes\": [0-9]+.*\"name\": \"strat\".*\"type\": \"u16\".*\"name\": \"lithok\".*\"units\": \"1\""
             ${QS} info ${D}/vars.qs --json)
# Every variable's structure, breakdown and attribute table, in the text and in JSON.
qs_vars_step(vars_info_structure cli_vars_info_structure cli_vars
             "variable strat:\nstructure: [0-9]+ nodes.*attributes: 3 described: 1000 NAWA.*variable lithok:\nstructure: [0-9]+ nodes.*file [0-9]+ bytes.*attributes: 5 described: 1 veen"
             ${QS} info ${D}/vars.qs)
qs_vars_step(vars_info_structure_json cli_vars_info_structure_json cli_vars
             "\"attribute_table\": \\[.*\"name\": \"veen\".*\"attributes\": 5,.*\"breakdown\": {.*\"name\": \"lithok\".*\"structure\": {.*\"nodes\": [1-9]"
             ${QS} info ${D}/vars.qs --json)
qs_vars_step(vars_validate cli_vars_validate cli_vars "OK \\(2 variables: strat, lithok\\)" ${QS} validate ${D}/vars.qs)
qs_vars_step(vars_sample cli_vars_sample cli_vars "^strat: 1000 NAWA; lithok: 1 veen\n" ${QS} sample ${D}/vars.qs 0 0 0)
qs_vars_step(vars_sample_pick cli_vars_sample_pick cli_vars "^2 klei\n" ${QS} sample ${D}/vars.qs 0 0 3 --var lithok)
qs_vars_step(vars_sample_json cli_vars_sample_json cli_vars "\"variable\": \"lithok\"" ${QS} sample ${D}/vars.qs 0 0 0 --json)
qs_vars_step(vars_column cli_vars_column cli_vars "variable strat:.*NAWA.*variable lithok:.*veen" ${QS} column ${D}/vars.qs 1 1)
qs_vars_step(vars_column_json cli_vars_column_json cli_vars "\"variable\": \"strat\"" ${QS} column ${D}/vars.qs 1 1 --json)
qs_vars_step(vars_borehole cli_vars_borehole cli_vars "borehole 1 at.*variable strat:.*NAWA.*variable lithok:.*veen"
             ${QS} borehole ${D}/vars.qs --world 120150 480250)
qs_vars_step(vars_borehole_json cli_vars_borehole_json cli_vars "\"variables\": \\[.*\"variable\": \"lithok\""
             ${QS} borehole ${D}/vars.qs --world 120150 480250 --json)
qs_vars_step(vars_borehole_csv cli_vars_borehole_csv cli_vars "id,x,y,variable,value.*,lithok,1,veen,"
             ${QS} borehole ${D}/vars.qs --world 120150 480250 --csv)
# NetCDF out and back in: every variable with every value equal, the CRS kept.
qs_vars_step(vars_export cli_vars_nc cli_vars "wrote .*vars_back.nc: 12x9x20 .*2 variables: strat lithok"
             ${QS} convert ${D}/vars.qs ${D}/vars_back.nc)
qs_vars_step(vars_reimport cli_vars_again cli_vars_nc "wrote .*vars_again.qs: 12x9x20, 2 variables"
             ${QS} convert ${D}/vars_back.nc ${D}/vars_again.qs)
qs_vars_step(vars_crs cli_vars_crs cli_vars_again "EPSG:28992" ${QS} georef ${D}/vars_again.qs)
foreach(v strat lithok)
  qs_vars_step(vars_decode_${v} cli_vars_raw_${v} cli_vars "wrote" ${QS} decode ${D}/vars.qs ${D}/vars_${v}.raw --var ${v})
  qs_vars_step(vars_decode_again_${v} cli_vars_raw_again_${v} cli_vars_again "wrote"
               ${QS} decode ${D}/vars_again.qs ${D}/vars_again_${v}.raw --var ${v})
  add_test(NAME cli_vars_same_${v} COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/vars_${v}.raw ${D}/vars_again_${v}.raw)
  set_tests_properties(cli_vars_same_${v} PROPERTIES LABELS "cli;gis"
                       FIXTURES_REQUIRED "cli_vars_raw_${v};cli_vars_raw_again_${v}")
endforeach()
qs_nc_fail(vars_other_grid "variable 'dikte' \\(z_coarse 10, y 9, x 12\\) is not on the grid of 'strat'"
             ${D}/vars_bad.qs ${QS} convert ${D}/geotop_vars.nc ${D}/vars_bad.qs --var strat,dikte)
qs_nc_fail(vars_default_other_grid "variable 'dikte' .* is not on the grid of 'strat'" ${D}/vars_all.qs
             ${QS} convert ${D}/geotop_vars.nc ${D}/vars_all.qs)
qs_nc_fail(vars_float_refused "variable 'kans_zand' holds the non-integral value .*--attr-tolerance kans_zand=T"
             ${D}/vars_float.qs ${QS} convert ${D}/geotop_vars.nc ${D}/vars_float.qs --var strat,kans_zand)
# With a tolerance a float is stored as codes of step 2T from its minimum (VARS Scale_Factor
# and Add_Offset); python/tests/test_cli.py checks the values of the NetCDF export against
# the bound.
qs_vars_step(vars_float cli_vars_float cli_nc_files "wrote .*vars_prob.qs: 12x9x20, 3 variables.*kans_zand: u8"
             ${QS} convert ${D}/geotop_vars.nc ${D}/vars_prob.qs --var strat,lithok,kans_zand
             --attr-tolerance kans_zand=0.005)
qs_vars_step(vars_float_info cli_vars_float_info cli_vars_float "kans_zand +u8 +units 1 .*value = code x 0.01 \\+ 0"
             ${QS} info ${D}/vars_prob.qs)
qs_nc_fail(vars_tolerance_unknown "'porosity' is not a variable being imported" ${D}/vars_tol.qs
           ${QS} convert ${D}/geotop_vars.nc ${D}/vars_tol.qs --var strat --attr-tolerance porosity=0.1)
qs_nc_fail(vars_unknown "no variable 'nope' in the file \\(it holds strat, lithok\\)" ${D}/vars_nope.raw
             ${QS} decode ${D}/vars.qs ${D}/vars_nope.raw --var nope)
set_tests_properties(cli_vars_unknown PROPERTIES FIXTURES_REQUIRED cli_vars)
qs_nc_fail(vars_to_raw "has 2 variables and .*holds one: choose it with --var" ${D}/vars_two.raw
             ${QS} convert ${D}/vars.qs ${D}/vars_two.raw)
set_tests_properties(cli_vars_to_raw PROPERTIES FIXTURES_REQUIRED cli_vars)
qs_nc_fail(nc_unknown_axes "cannot tell the axis order of variable 'lithok' \\(c, b, a\\)" ${D}/nc_axes.qs
           ${QS} convert ${D}/badaxes.nc ${D}/nc_axes.qs --var lithok)

# --- .vdb in and out, and the baseline representation files (--to) -------------------
find_program(VDB_PRINT vdb_print REQUIRED)  # OpenVDB's own tool (Debian libopenvdb-tools)
add_test(NAME cli_vdb_testdata COMMAND qs_make_vdb_testdata ${D})  # files written by OpenVDB's API
set_tests_properties(cli_vdb_testdata PROPERTIES FIXTURES_SETUP cli_vdb FIXTURES_REQUIRED cli_dir)

# qs_cli_step(NAME FIXTURE REQUIRED REGEX COMMAND...): a step that later tests build on.
function(qs_cli_step name fixture required regex)
  add_test(NAME cli_${name} COMMAND ${ARGN})
  set_tests_properties(cli_${name} PROPERTIES LABELS cli FIXTURES_SETUP ${fixture} FIXTURES_REQUIRED "${required}"
                       PASS_REGULAR_EXPRESSION "${regex}")
endfunction()
# qs_cli_same(NAME A B REQUIRED): files A and B are byte for byte equal.
function(qs_cli_same name a b required)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} -E compare_files ${a} ${b})
  set_tests_properties(cli_${name} PROPERTIES LABELS cli FIXTURES_REQUIRED "${required}")
endfunction()

# We write a .vdb; OpenVDB's vdb_print reads it back with the grid's name, type and active
# voxel count: the 6983 non-zero voxels of layered.raw (background 0).
qs_cli_step(vdb_write cli_vdb_out cli_data "grid 'attribute' \\(Int32Grid\\) 37x29x24 u8, 6983 active voxels"
            ${QS} convert ${D}/layered.raw ${D}/layered.vdb)
add_test(NAME cli_vdb_print COMMAND ${VDB_PRINT} -l ${D}/layered.vdb)
set_tests_properties(cli_vdb_print PROPERTIES LABELS cli FIXTURES_REQUIRED cli_vdb_out PASS_REGULAR_EXPRESSION
  "Name: attribute.*Type: Tree_int32_5_4_3.*Background value: 0.*Number of active voxels: +6,983\n")
qs_cli_step(vdb_write_named cli_vdb_named cli_data "grid 'strata'" ${QS} convert ${D}/layered.qs ${D}/named.vdb --grid strata)
add_test(NAME cli_vdb_print_named COMMAND ${VDB_PRINT} ${D}/named.vdb)
set_tests_properties(cli_vdb_print_named PROPERTIES LABELS cli FIXTURES_REQUIRED cli_vdb_named
                     PASS_REGULAR_EXPRESSION "strata +int32 ")

# Round trips through .vdb, compared byte for byte with the input.
qs_cli_step(vdb_to_raw cli_vdb_raw cli_vdb_out "wrote" ${QS} convert ${D}/layered.vdb ${D}/from_vdb.raw)
qs_cli_same(vdb_raw_same ${D}/layered.raw ${D}/from_vdb.raw cli_vdb_raw)
qs_cli_step(vdb_to_qs cli_vdb_qs cli_vdb_out "wrote" ${QS} convert ${D}/layered.vdb ${D}/from_vdb.qs)
qs_cli_step(vdb_qs_decode cli_vdb_qs_raw cli_vdb_qs "wrote" ${QS} decode ${D}/from_vdb.qs ${D}/from_vdb_qs.raw)
qs_cli_same(vdb_qs_same ${D}/layered.raw ${D}/from_vdb_qs.raw cli_vdb_qs_raw)
# The tiled build reads the grid one tile at a time.
qs_cli_step(vdb_tiled cli_vdb_tiled cli_vdb_out "wrote" ${QS} convert ${D}/layered.vdb ${D}/from_vdb_tiled.qs --tile 16 --workers 3)
qs_cli_step(vdb_tiled_decode cli_vdb_tiled_raw cli_vdb_tiled "wrote" ${QS} decode ${D}/from_vdb_tiled.qs ${D}/from_vdb_tiled.raw)
qs_cli_same(vdb_tiled_same ${D}/layered.raw ${D}/from_vdb_tiled.raw cli_vdb_tiled_raw)
qs_cli_step(qs_to_vdb cli_qs_vdb cli_data "6983 active voxels" ${QS} convert ${D}/layered.qs ${D}/from_qs.vdb)
qs_cli_step(qs_vdb_back cli_qs_vdb_raw cli_qs_vdb "wrote" ${QS} convert ${D}/from_qs.vdb ${D}/from_qs_vdb.raw)
qs_cli_same(qs_vdb_same ${D}/layered.raw ${D}/from_qs_vdb.raw cli_qs_vdb_raw)

# A .vdb written by OpenVDB's API: the first integer grid (after a float grid), its
# active bounding box as the extent; through .qs and back out to .vdb.
qs_cli_step(api_vdb_to_qs cli_api_qs "cli_vdb" "wrote .*23x17x16 u8" ${QS} convert ${D}/grids.vdb ${D}/grids.qs)
qs_cli_step(api_qs_to_vdb cli_api_vdb cli_api_qs "grid 'attribute'" ${QS} convert ${D}/grids.qs ${D}/grids_back.vdb)
add_test(NAME cli_api_vdb_print COMMAND ${VDB_PRINT} ${D}/grids_back.vdb)
set_tests_properties(cli_api_vdb_print PROPERTIES LABELS cli FIXTURES_REQUIRED cli_api_vdb
                     PASS_REGULAR_EXPRESSION "attribute +int32 ")
qs_cli_step(api_vdb_quantize cli_api_float "cli_vdb" "wrote .*11x7x9 u8"
            ${QS} convert ${D}/floats.vdb ${D}/floats.qs --quantize 0:1 --type u8)
qs_cli_step(api_vdb_grid cli_api_grid "cli_vdb" "wrote .*density.raw \\(1386 B\\)"  # 11x7x9 u16
            ${QS} convert ${D}/grids.vdb ${D}/density.raw --grid density --quantize auto)

# Every baseline file: written with --to, read back as an input, equal to the input.
foreach(rep dense sbr octree gigavoxels block444 zstd xz openvdb)
  qs_cli_step(to_${rep} cli_to_${rep} cli_data "wrote .*layered.${rep}: .*bpv on disk"
              ${QS} convert ${D}/layered.raw ${D}/layered.${rep} --to ${rep})
  qs_cli_step(from_${rep} cli_from_${rep} cli_to_${rep} "wrote" ${QS} convert ${D}/layered.${rep} ${D}/from_${rep}.raw)
  qs_cli_same(${rep}_same ${D}/layered.raw ${D}/from_${rep}.raw cli_from_${rep})
endforeach()
qs_cli_test(info_baseline 0 "octree volume 37x29x24 u8" ${QS} info ${D}/layered.octree)
set_tests_properties(cli_info_baseline PROPERTIES FIXTURES_REQUIRED "cli_data;cli_to_octree")

# Unsupported inputs: one line naming the grid or the problem, exit code 2.
qs_cli_fail(vdb_vectors "grid 'velocity' is of type vec3s" ${D}/v.qs ${QS} convert ${D}/vectors.vdb ${D}/v.qs)
qs_cli_fail(vdb_float "grid 'density' holds float values.*--quantize" ${D}/f.qs ${QS} convert ${D}/floats.vdb ${D}/f.qs)
qs_cli_fail(vdb_no_grid "no grid named 'nope' \\(grids: 'density' \\(float\\), 'strata' \\(int32\\)"
            ${D}/n.qs ${QS} convert ${D}/grids.vdb ${D}/n.qs --grid nope)
qs_cli_fail(vdb_negative "grid 'signed' holds values in \\[-3, 4\\]" ${D}/s.qs ${QS} convert ${D}/negative.vdb ${D}/s.qs)
qs_cli_fail(vdb_empty "grid 'nothing' has no active voxels" ${D}/e.qs ${QS} convert ${D}/empty.vdb ${D}/e.qs)
qs_cli_fail(vdb_bad_quantize "--quantize must be LO:HI" ${D}/q.qs ${QS} convert ${D}/floats.vdb ${D}/q.qs --quantize 1)
qs_cli_fail(vdb_not_vdb "notqs.vdb" ${D}/nv.qs ${QS} convert ${D}/notqs.vdb ${D}/nv.qs)
qs_cli_fail(quantize_raw "--quantize and --inactive apply to .vdb inputs" ${D}/qr.qs
            ${QS} convert ${D}/layered.raw ${D}/qr.qs --quantize auto)
qs_cli_fail(to_unknown "unknown representation 'pyramid'" ${D}/p.bin ${QS} convert ${D}/layered.raw ${D}/p.bin --to pyramid)
qs_cli_fail(to_quadstack "write a .qs file instead" ${D}/p.bin ${QS} convert ${D}/layered.raw ${D}/p.bin --to quadstack)
set_tests_properties(cli_vdb_vectors cli_vdb_float cli_vdb_no_grid cli_vdb_negative cli_vdb_empty cli_vdb_bad_quantize
                     PROPERTIES FIXTURES_REQUIRED "cli_data;cli_bad;cli_vdb")
add_test(NAME cli_bad_notvdb COMMAND ${CMAKE_COMMAND} -E copy ${D}/layered.raw.json ${D}/notqs.vdb)
set_tests_properties(cli_bad_notvdb PROPERTIES FIXTURES_SETUP cli_bad FIXTURES_REQUIRED cli_data)

# qs gen: generated volumes, raw and .qs; the .qs path and the raw path give the same voxels.
qs_cli_test(gen_list 0 "terrain1 +1024x512x250" ${QS} gen --list)
qs_cli_test(gen_help 0 "--preview" ${QS} gen --help)
qs_cli_test(gen_raw 0 "layers.*runs per column: mean [0-9.]+, min [0-9]+, max [0-9]+.*sbr: " ${QS} gen strata ${D}/gen_strata.raw --scale 0.25 --stats)
qs_cli_test(gen_qs 0 "wrote .*gen_strata.qs: 64x64x64 u8.*bpv" ${QS} gen strata ${D}/gen_strata.qs --scale 0.25 -v)
qs_cli_test(gen_preview 0 "wrote preview" ${QS} gen wing ${D}/gen_wing.qs --scale 0.0625 --type u16 --preview ${D}/gen_wing.png)
qs_cli_test(gen_stats_only 0 "distinct column sequences" ${QS} gen many-runs --scale 0.0625 --stats)
set_tests_properties(cli_gen_raw cli_gen_qs PROPERTIES FIXTURES_SETUP gen_data)
qs_cli_test(gen_validate 0 "OK" ${QS} validate ${D}/gen_strata.qs)
qs_cli_test(gen_decode 0 "wrote" ${QS} decode ${D}/gen_strata.qs ${D}/gen_strata_decoded.raw)
qs_cli_test(gen_info 0 "volume: 64x64x64 u8" ${QS} info ${D}/gen_strata.qs)
# Brick leaves (format 1.1): a noise volume becomes bricks, which info counts and validate
# checks; --no-bricks builds stacks only (format 1.0).
qs_cli_test(bricks_gen_raw 0 "wrote" ${QS} gen noise ${D}/gen_noise.raw --scale 0.125)
set_tests_properties(cli_bricks_gen_raw PROPERTIES FIXTURES_SETUP bricks_raw)
qs_cli_test(bricks_convert 0 "wrote .*bpv" ${QS} convert ${D}/gen_noise.raw ${D}/bricks.qs)
qs_cli_test(bricks_convert_off 0 "wrote .*bpv" ${QS} convert --no-bricks --storage mapped ${D}/gen_noise.raw ${D}/no_bricks.qs)
set_tests_properties(cli_bricks_convert cli_bricks_convert_off PROPERTIES FIXTURES_REQUIRED "cli_data;bricks_raw"
                     FIXTURES_SETUP bricks_qs)
qs_cli_test(bricks_info 0 "format 1.1.*BDIR required.*BDAT required.*bricks: 1 \\(format 1.1\\)" ${QS} info ${D}/bricks.qs)
qs_cli_test(bricks_info_json 0 "\"brick_data\": [1-9]" ${QS} info --json ${D}/bricks.qs)
qs_cli_test(bricks_info_off 0 "format 1.0" ${QS} info ${D}/no_bricks.qs)
qs_cli_test(bricks_validate 0 "OK" ${QS} validate ${D}/bricks.qs)
qs_cli_test(bricks_render_cpu 0 "wrote" ${QS} render ${D}/bricks.qs -o ${D}/bricks.png --size 48x32)
set_tests_properties(cli_bricks_info cli_bricks_info_json cli_bricks_info_off cli_bricks_validate cli_bricks_render_cpu
                     PROPERTIES FIXTURES_REQUIRED "cli_data;bricks_qs")
set_tests_properties(cli_gen_validate cli_gen_decode cli_gen_info PROPERTIES FIXTURES_REQUIRED "cli_data;gen_data")
add_test(NAME cli_gen_same_bytes COMMAND ${CMAKE_COMMAND} -E compare_files ${D}/gen_strata.raw ${D}/gen_strata_decoded.raw)
set_tests_properties(cli_gen_same_bytes PROPERTIES LABELS cli DEPENDS cli_gen_decode FIXTURES_REQUIRED "cli_data;gen_data")
qs_cli_fail(gen_unknown_family "unknown family 'granite'" ${D}/gen_bad.raw ${QS} gen granite ${D}/gen_bad.raw)
qs_cli_fail(gen_bad_scale "scale must be a positive number" ${D}/gen_bad.raw ${QS} gen strata ${D}/gen_bad.raw --scale -2)
qs_cli_fail(gen_bad_type "unknown attribute type" ${D}/gen_bad.raw ${QS} gen strata ${D}/gen_bad.raw --type f32)
qs_cli_fail(gen_bad_dims "at least 1" ${D}/gen_bad.raw ${QS} gen strata ${D}/gen_bad.raw --dims 8 0 8)
qs_cli_fail(gen_bad_output "unsupported output format" ${D}/gen_bad.xyz ${QS} gen strata ${D}/gen_bad.xyz --scale 0.1)
qs_cli_fail(gen_no_family "missing FAMILY" ${D}/none ${QS} gen)
# qs validate and qs info on the golden files of format-spec/vectors.
set(V ${PROJECT_SOURCE_DIR}/format-spec/vectors)
function(qs_vector_test name rc regex)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=${rc} "-DREGEX=${regex}" -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;format")
endfunction()
qs_vector_test(validate_vector 0 "OK" ${QS} validate ${V}/layered_37x29x24_u8_optional.qs)
qs_vector_test(validate_vector_minor_1_1 0 "OK" ${QS} validate ${V}/minor_1_1_extensions_20x12x10_u8.qs)
# Bricks by payload layout, in the text and in JSON.
qs_vector_test(info_brick_layouts 0 "bricks: [0-9]+ \\(format 1.1\\).*; layouts: .*[0-9]+ column runs"
               ${QS} info ${V}/bricks_column_runs_31x27x40_u16.qs)
qs_vector_test(info_brick_layouts_json 0 "\"brick_layouts\": {[^}]*\"column_runs\": [1-9]"
               ${QS} info --json ${V}/bricks_column_runs_31x27x40_u16.qs)
qs_vector_test(info_brick_layouts_dictionary 0 "layouts: [^\n]*[0-9]+ dictionary"
               ${QS} info ${V}/bricks_dictionary_37x29x19_u16.qs)
qs_vector_test(validate_vector_tree_cycle 1 "INVALID: tree-cycle \\(11\\)" ${QS} validate ${V}/invalid/tree_cycle_self.qs)
qs_vector_test(validate_vector_tops 1 "INVALID: invariant-violation \\(10\\): column" ${QS} validate
               ${V}/invalid/tops_decreasing.qs)
qs_vector_test(validate_vector_checksum 1 "INVALID: checksum-mismatch \\(6\\)" ${QS} validate
               ${V}/invalid/section_checksum_mismatch.qs)
qs_vector_test(validate_vector_truncated 1 "INVALID: truncated \\(5\\)" ${QS} validate ${V}/invalid/truncated_section.qs)
# The MIPS section: its layout at load, every texel against its footprint by qs validate.
qs_vector_test(validate_vector_mips 0 "OK" ${QS} validate ${V}/mips_layered_37x29x24_u8.qs)
qs_vector_test(validate_vector_mips_texel 1
               "INVALID: invariant-violation \\(10\\): section MIPS: heightfield [0-9]+ level [0-9]+ texel \\([0-9]+, [0-9]+\\) holds \\[[0-9]+, [0-9]+\\] \\(Min > Max\\), but the heights of its footprint"
               ${QS} validate ${V}/invalid/mips_min_above_max.qs)
qs_vector_test(validate_vector_mips_layout 1 "INVALID: corrupt \\(7\\): .*section MIPS: entry [0-9]+: [0-9]+ levels from level" ${QS} validate
               ${V}/invalid/mips_level_count.qs)
qs_vector_test(validate_vector_block 1 "INVALID: corrupt \\(7\\).*block heightfield: Width_Bits is 7" ${QS} validate
               ${V}/invalid/block_width_bits_7.qs)
qs_vector_test(info_vector_json 0 "\"id\": \"GEOR\"" ${QS} info --json ${V}/layered_37x29x24_u8_optional.qs)
qs_vector_test(info_vector_unknown_section 0 "XTRA optional" ${QS} info ${V}/unknown_optional_section_16x16x16_u8.qs)

# qs render: direct rendering to PNG and OpenEXR, every ray caster; bad sizes, views, modes,
# transfer functions and clip boxes give one line and exit code 2, and no image.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/tf.json
  "{\"background\": [1, 1, 1, 1], \"attributes\": [{\"value\": 1, \"color\": \"#ff0000\", \"opacity\": 0.3}]}\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_tf.json "{\"attributes\": [{\"value\": 1, \"opacity\": 3}]}\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/broken_tf.json "{\"attributes\": [\n")
set(TFD ${CMAKE_CURRENT_BINARY_DIR})
qs_cli_test(render_help 0 "--camera TEXT +AZIMUTH,ELEVATION,DISTANCE.*--repr TEXT=quadstack" ${QS} render --help)
qs_cli_test(render_png 0 "wrote .*render.png: 96x64 surface, view 0, quadstack on the CPU .*M rays/s, [0-9.]+% of pixels"
            ${QS} render ${D}/layered.qs -o ${D}/render.png --size 96x64)
qs_cli_test(render_exr 0 "wrote .*render.exr: 96x64 composite, view 4, quadstack"
            ${QS} render ${D}/layered.qs -o ${D}/render.exr --size 96x64 --view 4 --mode composite --tf ${TFD}/tf.json
            --hide 2 --opacity 3=0.5 --clip 2,2,2,30,25,20 --threads 1)
qs_cli_test(render_camera 0 "camera 10,20,0.8, quadstack .*median of 2" ${QS} render ${D}/layered.qs
            -o ${D}/render_camera.png --size 64x48 --camera 10,20,0.8 --fov 30 --frames 2)
qs_cli_test(render_raw_dense 0 "dense on the CPU" ${QS} render ${D}/layered.raw -o ${D}/render_dense.png --size 96x64
            --repr dense --view 2)
qs_cli_test(render_octree 0 "octree on the CPU" ${QS} render ${D}/layered.qs -o ${D}/render_octree.png --size 96x64
            --repr octree --mode composite)
qs_cli_test(render_block444 0 "block444 on the CPU" ${QS} render ${D}/layered.qs -o ${D}/render_block444.png
            --size 96x64 --repr block444)
qs_cli_test(render_embree 0 "embree on the CPU" ${QS} render ${D}/layered.qs -o ${D}/render_embree.png --size 96x64
            --repr embree --view 1)
qs_cli_fail(render_bad_size "^qs: error: --size must be WIDTHxHEIGHT" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --size 96by64)
qs_cli_fail(render_zero_size "^qs: error: --size must be WIDTHxHEIGHT" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --size 0x64)
qs_cli_fail(render_bad_view "^qs: error: --view must be 0..4 \\(got 7\\)" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --view 7)
qs_cli_fail(render_view_and_camera "give --view or --camera, not both" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --view 1 --camera 1,2,3)
qs_cli_fail(render_bad_camera "--camera must be AZIMUTH,ELEVATION,DISTANCE" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --camera 1,2)
qs_cli_fail(render_bad_mode "^qs: error: unknown render mode 'xray' \\(expected surface or composite\\)" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --mode xray)
qs_cli_fail(render_bad_tf "^qs: error: .*bad_tf.json: attributes\\[0\\].opacity: must be a number in \\[0, 1\\]"
            ${D}/bad_render.png ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --tf ${TFD}/bad_tf.json)
qs_cli_fail(render_broken_tf "^qs: error: .*broken_tf.json: not valid JSON" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --tf ${TFD}/broken_tf.json)
qs_cli_fail(render_missing_tf "cannot open transfer function" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --tf ${TFD}/nope.json)
qs_cli_fail(render_bad_hide "--hide: 'x' is not an attribute value" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --hide 1,x)
qs_cli_fail(render_bad_opacity "--opacity: '3=2' is not VALUE=OPACITY" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --opacity 3=2)
qs_cli_fail(render_bad_clip "clip box .* is empty or not inside the volume 37x29x24" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --clip 0,0,0,40,10,10)
qs_cli_fail(render_bad_format "unsupported image format '.jpg'" ${D}/bad_render.jpg
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.jpg)
qs_cli_fail(render_bad_repr "unknown --repr 'vtk'" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --repr vtk)
qs_cli_fail(render_bad_backend "unknown backend 'vulkan'" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --backend vulkan)
qs_cli_fail(render_embree_composite "--repr embree renders --mode surface only" ${D}/bad_render.png
            ${QS} render ${D}/layered.qs -o ${D}/bad_render.png --repr embree --mode composite)
qs_cli_fail(render_missing_input "does not exist" ${D}/bad_render.png ${QS} render ${D}/nope.qs -o ${D}/bad_render.png)

# Real proportions, world coordinates, legend and scale bar. geo.qs is layered.qs with a
# GeoTOP-like georeference (100 m x 100 m x 0.5 m voxels, origin 120000 480000 -12).
set(JSON_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/json_check.cmake)
set(GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden)
# qs_json_test(NAME "CMD" ["CMD2"] [CHECKS ...] [SAME ...] [SAME_FILES A B] [TALLER MEMBER]): json_check.cmake.
function(qs_json_test name cmd)
  cmake_parse_arguments(PARSE_ARGV 2 J "" "CMD2;CHECKS;SAME;TALLER" "SAME_FILES")
  # Lists travel with '|' between their items: add_test would split them at ';'.
  string(REPLACE ";" "|" cmd "${cmd}")
  set(args "-DCMD=${cmd}")
  foreach(k CMD2 CHECKS SAME TALLER SAME_FILES)
    if(DEFINED J_${k})
      string(REPLACE ";" "|" v "${J_${k}}")
      list(APPEND args "-D${k}=${v}")
    endif()
  endforeach()
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} ${args} -P ${JSON_CHECK})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;render;geo" FIXTURES_REQUIRED cli_geo)
endfunction()
set(R ${QS} render)
# Exaggeration 1 on a file without a georeference (unit spacing) is the image the voxel-space
# camera gave, byte for byte (the golden PNG); so is 200 on geo.qs, where 200 x 0.5 m = 100 m.
qs_json_test(render_exaggeration_1 "${R};${D}/layered.qs;-o;${D}/render_e1.png;--size;96x64;--exaggeration;1;--json"
             CHECKS "exaggeration=1.0|scale.2=1.0" SAME_FILES ${D}/render_e1.png ${GOLDEN}/render_layered_view0_96x64.png)
qs_json_test(render_exaggeration_200 "${R};${D}/geo.qs;-o;${D}/render_e200.png;--size;96x64;--exaggeration;200;--json"
             CHECKS "spacing.2=0.5|scale.1=1.0|scale.2=1.0"
             SAME_FILES ${D}/render_e200.png ${GOLDEN}/render_layered_view0_96x64.png)
# auto: 37 x 100 m across, 24 x 0.5 m high: the largest nice E with 12 m x E <= 3700 m / 2 is 100.
qs_json_test(render_exaggeration_auto "${R};${D}/geo.qs;-o;${D}/render_auto.png;--size;96x64;--json"
             CHECKS "exaggeration=100.0|exaggeration_auto=ON|scale.2=0.5")
qs_geo_test(render_exaggeration_auto_text 0 "vertical exaggeration 100 \\(auto\\)" ${R} ${D}/geo.qs
            -o ${D}/render_auto.png --size 96x64)
qs_json_test(render_exaggeration_no_georef "${R};${D}/layered.qs;-o;${D}/render_auto1.png;--size;96x64;--json"
             CHECKS "exaggeration=1.0|exaggeration_auto=ON")
# A side view: the model's rows grow from E = 50 to E = 200.
qs_json_test(render_exaggeration_taller
             "${R};${D}/geo.qs;-o;${D}/render_e50.png;--size;160x120;--camera;20,5,1;--exaggeration;50;--json"
             CMD2 "${R};${D}/geo.qs;-o;${D}/render_e200s.png;--size;160x120;--camera;20,5,1;--exaggeration;200;--json"
             TALLER shown.rows)
# A top view from 10 km above the model's bottom, fov 90 on 200 rows: 0.01 pixels per metre
# at the target's depth, a bar of 10 km in 100 pixels, and the 3700 m x 2900 m model spans
# 38 x 30 pixel columns and rows (its top is 12 m nearer).
qs_json_test(render_scale_bar
             "${R};${D}/geo.qs;-o;${D}/render_bar.png;--eye;121850,481450,9988;--target;121850,481450,-12;--fov;90;--size;300x200;--exaggeration;1;--scale-bar;--json"
             CHECKS "scale_bar.label=10 km|scale_bar.length=10000.0|scale_bar.bar.2=100|camera.eye.2=100.0|shown.columns.0=131|shown.columns.1=168|shown.rows.0=85|shown.rows.1=114")
# The same top view, orthographic: 0.01 pixels per metre everywhere, so the model covers
# exactly 37 x 29 pixels (the eye 5 m off the grid's lines, so that no pixel centre lies on
# a voxel face: columns 131..167 show x = px - 131 + 0.05, rows 86..114 y = 114.05 - py).
qs_json_test(render_scale_bar_ortho
             "${R};${D}/geo.qs;-o;${D}/render_bar_ortho.png;--eye;121855,481455,9988;--target;121855,481455,-12;--fov;90;--size;300x200;--exaggeration;1;--scale-bar;--ortho;--json"
             CHECKS "camera.projection=orthographic|scale_bar.label=10 km|scale_bar.bar.2=100|scale_bar.at=everywhere|shown.columns.0=131|shown.columns.1=167|shown.rows.0=86|shown.rows.1=114")
# The legend lists the shown units the variable holds: the hidden ones are left out.
qs_json_test(render_legend "${R};${D}/geo.qs;-o;${D}/render_legend.png;--size;160x100;--legend;--hide;2,unit one;--json"
             CHECKS "legend#=4|legend.0.value=0|legend.1.value=3|legend.2.value=4|legend.3.value=5|legend.0.name=value 0")
qs_json_test(render_legend_all "${R};${D}/geo.qs;-o;${D}/render_legend_all.png;--size;160x100;--legend;--json"
             CHECKS "legend#=6|legend.1.name=unit one|legend.1.swatch.0=175")
# A raw input's legend: the distinct values of its voxels (the same model, the same units).
qs_json_test(render_legend_raw "${R};${D}/layered.raw;-o;${D}/render_legend_raw.png;--size;160x100;--legend;--json"
             CHECKS "legend#=6|legend.0.value=0|legend.5.value=5")
# --clip-world covers the voxels of the voxel clip: the same image.
qs_json_test(render_clip_world
             "${R};${D}/geo.qs;-o;${D}/render_clipw.png;--size;96x64;--clip-world;120500,480300,-10,123000,482000,-3;--json"
             CMD2 "${R};${D}/geo.qs;-o;${D}/render_clipv.png;--size;96x64;--clip;5,3,4,30,20,18;--json"
             CHECKS "clip.0=5|clip.2=4|clip.5=18" SAME clip SAME_FILES ${D}/render_clipw.png ${D}/render_clipv.png)
# qs column --world: the runs of the column that holds the point.
qs_json_test(column_world "${QS};column;${D}/geo.qs;--world;120150;480250;--json"
             CMD2 "${QS};column;${D}/geo.qs;1;2;--json" CHECKS "x=1|y=2|world.0=120150.0" SAME runs)
qs_json_test(column_lonlat "${QS};column;${D}/geo.qs;--lonlat;4.8762;52.3092;--json"
             CMD2 "${QS};column;${D}/geo.qs;1;2;--json" CHECKS "x=1|y=2" SAME runs)
# --json of demo and bench, and the VTK ImageData of qs convert (its cells are checked
# against the volume in tests/gis/test_vtk.cpp and, through VTK, in python/tests).
qs_json_test(demo_json "${QS};demo;--scale;0.25;--out;${D}/demo_json;--json"
             CHECKS "family=strata|dims.0=64|samples#=6|samples.0.ok=ON|round_trip.lossless=ON|column.runs#=10")
qs_json_test(bench_json
             "${QS};bench;--quick;--sizes-only;--no-plots;--no-vtk;--no-zarr;--families;strata;--reps;sbr,quadstack;--out;${D}/bench_json;--json"
             CHECKS "exit=0|out=${D}/bench_json|results.datasets#=1|results.variants#=2")
qs_json_test(convert_vti "${QS};convert;${D}/geo.qs;${D}/geo.vti;--vti-piece-planes;5;--json"
             CHECKS "output=${D}/geo.vti|format=vti")
function(qs_geo_fail name regex output)
  add_test(NAME cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=2 "-DREGEX=${regex}" -DNOFILE=${output}
           -P ${EXPECT})
  set_tests_properties(cli_${name} PROPERTIES LABELS "cli;geo" FIXTURES_REQUIRED cli_geo)
endfunction()
qs_geo_fail(column_world_outside "point \\(0, 0\\) is outside the model's footprint.*extent is x \\[120000, 123700\\], y \\[480000, 482900\\]"
            ${D}/none ${QS} column ${D}/geo.qs --world 0 0)
qs_geo_fail(column_world_and_voxel "not both" ${D}/none ${QS} column ${D}/geo.qs 1 2 --world 120150 480250)
qs_geo_fail(column_no_position "needs voxel coordinates X Y, or --world" ${D}/none ${QS} column ${D}/geo.qs)
qs_geo_fail(render_clip_world_outside
            "--clip-world \\(120500, 480300, -10\\) .. \\(130000, 482000, -3\\) is not inside the model.*extent is x \\[120000, 123700\\]"
            ${D}/bad_render.png ${R} ${D}/geo.qs -o ${D}/bad_render.png --clip-world 120500,480300,-10,130000,482000,-3)
qs_geo_fail(render_clip_world_empty "--clip-world .* is empty within the model: it maps to voxels \\[5, 5\\]" ${D}/bad_render.png
            ${R} ${D}/geo.qs -o ${D}/bad_render.png --clip-world 120500,480300,-10,120500,482000,-3)
qs_geo_fail(column_world_nogeoref "no georeference" ${D}/none ${QS} column ${D}/layered.qs --world 1 2)
qs_geo_fail(render_clip_world_nogeoref "no georeference" ${D}/bad_render.png
            ${R} ${D}/layered.qs -o ${D}/bad_render.png --clip-world 0,0,0,1,1,1)
qs_geo_fail(render_eye_nogeoref "no georeference" ${D}/bad_render.png
            ${R} ${D}/layered.qs -o ${D}/bad_render.png --eye 0,0,100 --target 1,1,1)
qs_geo_fail(render_eye_alone "--eye and --target go together" ${D}/bad_render.png
            ${R} ${D}/geo.qs -o ${D}/bad_render.png --eye 0,0,100)
qs_geo_fail(render_eye_and_view "not several" ${D}/bad_render.png
            ${R} ${D}/geo.qs -o ${D}/bad_render.png --eye 0,0,100 --target 1,1,1 --view 2)
qs_geo_fail(render_bad_exaggeration "--exaggeration must be auto or a positive number \\(got '-2'\\)" ${D}/bad_render.png
            ${R} ${D}/geo.qs -o ${D}/bad_render.png --exaggeration -2)
qs_geo_fail(render_word_exaggeration "--exaggeration must be auto or a positive number" ${D}/bad_render.png
            ${R} ${D}/geo.qs -o ${D}/bad_render.png --exaggeration tall)
if(QS_HAVE_TEXT)
  qs_geo_fail(render_legend_exr "--legend and --scale-bar draw beside a PNG image" ${D}/bad_render.exr
              ${R} ${D}/geo.qs -o ${D}/bad_render.exr --legend)
else()
  qs_geo_fail(render_legend_absent "^qs: error: qs render --legend needs the TEXT feature; this qs was built without"
              ${D}/bad_render.png ${R} ${D}/geo.qs -o ${D}/bad_render.png --legend)
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/reliability.cmake)
