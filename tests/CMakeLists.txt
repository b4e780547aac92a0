find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: one binary per module folder keeps builds incremental.
add_executable(qs_core_tests
  core/test_core.cpp
)
target_include_directories(qs_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qs_core_tests PRIVATE QuadStack::qs GTest::gtest GTest::gtest_main)
qs_apply_options(qs_core_tests)
gtest_discover_tests(qs_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

# find_package(QuadStack) from a separate project.
add_test(NAME consumer_find_package
         COMMAND ${CMAKE_COMMAND} -DBIN=${CMAKE_BINARY_DIR} -DSRC=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer_find_package PROPERTIES LABELS install)

add_subdirectory(cli)
add_subdirectory(format)
add_subdirectory(fuzz)
