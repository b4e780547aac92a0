find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(qs_unit_tests
  test_core.cpp
)
target_link_libraries(qs_unit_tests PRIVATE QuadStack::qs GTest::gtest GTest::gtest_main)
qs_apply_options(qs_unit_tests)
gtest_discover_tests(qs_unit_tests DISCOVERY_TIMEOUT 60)
