# The OpenGL ray casters (renderer/) against the CPU reference, headless: EGL surfaceless
# on Mesa llvmpipe where available; the X11 path and the viewer under a private Xvfb
# (xvfb-run), so that ctest needs no DISPLAY.
add_executable(qs_gl_tests
  ${CMAKE_CURRENT_SOURCE_DIR}/../render/render_fixtures.cpp
  test_gl.cpp
)
target_include_directories(qs_gl_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../render ${CMAKE_CURRENT_SOURCE_DIR}/..
                                               ${PROJECT_SOURCE_DIR}/format-spec/tools)
target_compile_definitions(qs_gl_tests PRIVATE QS_VECTOR_DIR="${PROJECT_SOURCE_DIR}/format-spec/vectors")
target_link_libraries(qs_gl_tests PRIVATE qsgl PkgConfig::EPOXY qsconvert QuadStack::gen GTest::gtest GTest::gtest_main)
qs_apply_options(qs_gl_tests)
gtest_discover_tests(qs_gl_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS gl)

# The CLI: `qs render --backend gl` headless (EGL, or X11 under a private Xvfb), and the
# viewer's scripted mode under a private Xvfb (xvfb-run -a picks a free display).
set(GD ${CMAKE_CURRENT_BINARY_DIR}/data)
set(QS $<TARGET_FILE:qs>)
set(RUN ${PROJECT_SOURCE_DIR}/tests/cli/expect.cmake)
find_program(XVFB_RUN xvfb-run REQUIRED)
add_test(NAME gl_cli_setup COMMAND ${CMAKE_COMMAND} -E make_directory ${GD})
add_test(NAME gl_cli_data COMMAND qs gen strata ${GD}/strata.qs --dims 48 40 24 --seed 5)
# A file with brick intervals (format 1.1): at this size the battery family is brick leaves
# between flat slabs (terminal intervals cut out of the bricks).
add_test(NAME gl_cli_data_bricks COMMAND qs gen battery ${GD}/battery.qs --dims 40 40 32 --seed 5)
set_tests_properties(gl_cli_setup PROPERTIES FIXTURES_SETUP gl_dir)
set_tests_properties(gl_cli_data gl_cli_data_bricks PROPERTIES FIXTURES_SETUP gl_data FIXTURES_REQUIRED gl_dir)

# qs_gl_cli_test(NAME RC REGEX FILE COMMAND...): FILE "" when the command writes none.
function(qs_gl_cli_test name rc regex out)
  set(extra)
  if(out)
    set(extra -DFILE=${out})
  endif()
  add_test(NAME gl_cli_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${ARGN}" -DRC=${rc} "-DREGEX=${regex}" ${extra} -P ${RUN})
  set_tests_properties(gl_cli_${name} PROPERTIES LABELS "gl;cli" FIXTURES_REQUIRED gl_data)
endfunction()

qs_gl_cli_test(render 0 "on OpenGL \\(.*4\\.[5-9]" ${GD}/gl.png
  ${QS} render ${GD}/strata.qs -o ${GD}/gl.png --size 128x72 --view 1 --backend gl)
qs_gl_cli_test(render_composite_exr 0 "composite.*on OpenGL" ${GD}/gl.exr
  ${QS} render ${GD}/strata.qs -o ${GD}/gl.exr --size 96x64 --mode composite --backend gl --hide 1)
qs_gl_cli_test(render_bricks 0 "composite, view 2, quadstack on OpenGL" ${GD}/gl_bricks.png
  ${QS} render ${GD}/battery.qs -o ${GD}/gl_bricks.png --size 64x48 --view 2 --mode composite --backend gl)
qs_gl_cli_test(render_dense 0 "dense on OpenGL" ${GD}/gl_dense.png
  ${QS} render ${GD}/strata.qs -o ${GD}/gl_dense.png --size 96x64 --backend gl --repr dense)
qs_gl_cli_test(render_octree_refused 2 "--backend gl renders --repr quadstack or dense" ""
  ${QS} render ${GD}/strata.qs -o ${GD}/gl_octree.png --backend gl --repr octree)
qs_gl_cli_test(render_x11 0 "x11" ${GD}/gl_x11.png
  ${XVFB_RUN} -a env QS_GL_PLATFORM=x11 ${QS} render ${GD}/strata.qs -o ${GD}/gl_x11.png --size 96x64 --backend gl)
qs_gl_cli_test(render_no_display 2 "no OpenGL 4.5 core context.*DISPLAY is not set" ""
  env -u DISPLAY QS_GL_PLATFORM=x11 ${QS} render ${GD}/strata.qs -o ${GD}/gl_none.png --backend gl)
qs_gl_cli_test(view_scripted 0 "rendered 3 frames" ${GD}/view.png
  ${XVFB_RUN} -a -s "-screen 0 640x480x24" ${QS} view ${GD}/strata.qs --size 200x150 --frames 3 --screenshot ${GD}/view.png)
qs_gl_cli_test(view_ortho 0 "rendered 2 frames" ${GD}/view_ortho.png
  ${XVFB_RUN} -a -s "-screen 0 640x480x24" ${QS} view ${GD}/strata.qs --size 200x150 --frames 2 --ortho --exaggeration 3
  --screenshot ${GD}/view_ortho.png)
qs_gl_cli_test(view_bad_exaggeration 2 "--exaggeration must be auto or a positive number \\(got '-1'\\)" ""
  env -u DISPLAY ${QS} view ${GD}/strata.qs --frames 1 --exaggeration=-1)
qs_gl_cli_test(view_no_display 2 "qs view needs a display" ""
  env -u DISPLAY ${QS} view ${GD}/strata.qs --frames 1)
