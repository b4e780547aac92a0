# Rendering: the QuadStack ray caster against the baselines' (tests/render).
add_executable(qs_render_tests
  render_fixtures.cpp
  test_render_match.cpp
  test_render_embree.cpp
  test_render_io.cpp
  test_render_camera.cpp
  test_render_decoded.cpp
)
if(QS_HAVE_TEXT)
  target_sources(qs_render_tests PRIVATE test_overlay.cpp)
endif()
target_include_directories(qs_render_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(qs_render_tests PRIVATE qsrender QuadStack::gen PNG::PNG OpenEXR::OpenEXR GTest::gtest GTest::gtest_main)
qs_apply_options(qs_render_tests)
gtest_discover_tests(qs_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS render)
