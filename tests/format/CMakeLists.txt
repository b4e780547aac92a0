# Format tests: the golden vectors of format-spec/vectors, the specification's example
# dump and error code table, the reader's robustness on damaged files, and bit-exact,
# deterministic write/read round trips.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
set(qs_format_defs QS_VECTOR_DIR="${PROJECT_SOURCE_DIR}/format-spec/vectors"
                   QS_SPEC_PATH="${PROJECT_SOURCE_DIR}/format-spec/quadstack-format.md")

add_executable(qs_format_tests test_vectors.cpp test_robustness.cpp test_spec.cpp test_roundtrip.cpp test_compact.cpp)
target_compile_definitions(qs_format_tests PRIVATE ${qs_format_defs})
target_include_directories(qs_format_tests PRIVATE ${PROJECT_SOURCE_DIR}/format-spec/tools ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(qs_format_tests PRIVATE QuadStack::qs OpenSSL::Crypto GTest::gtest GTest::gtest_main)
qs_apply_options(qs_format_tests)
# The tests are parameterised by the vector manifests, read at run time: list them when
# ctest runs (PRE_TEST), so that a new vector is a new test without a rebuild.
gtest_discover_tests(qs_format_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS format)

# The vector and robustness tests once more under AddressSanitizer and
# UndefinedBehaviorSanitizer, with libqs's file code compiled with the sanitizers
# (qs_libqs_asan, tests/CMakeLists.txt).
if(QS_FORMAT_SANITIZED_TESTS)
  add_executable(qs_format_asan_tests test_vectors.cpp test_robustness.cpp)
  target_include_directories(qs_format_asan_tests PRIVATE ${PROJECT_SOURCE_DIR}/format-spec/tools)
  target_compile_definitions(qs_format_asan_tests PRIVATE ${qs_format_defs})
  target_link_libraries(qs_format_asan_tests PRIVATE qs_libqs_asan OpenSSL::Crypto GTest::gtest GTest::gtest_main)
  qs_apply_options(qs_format_asan_tests)
  gtest_discover_tests(qs_format_asan_tests TEST_PREFIX sanitized. DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
                       PROPERTIES LABELS "format;sanitize" ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1")
endif()
