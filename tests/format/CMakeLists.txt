# Format tests: the golden vectors of format-spec/vectors, the specification's example
# dump and error code table, the reader's robustness on damaged files, and bit-exact,
# deterministic write/read round trips.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
set(qs_format_defs QS_VECTOR_DIR="${PROJECT_SOURCE_DIR}/format-spec/vectors"
                   QS_SPEC_PATH="${PROJECT_SOURCE_DIR}/format-spec/quadstack-format.md")

add_executable(qs_format_tests test_vectors.cpp test_robustness.cpp test_spec.cpp test_roundtrip.cpp)
target_compile_definitions(qs_format_tests PRIVATE ${qs_format_defs})
target_include_directories(qs_format_tests PRIVATE ${PROJECT_SOURCE_DIR}/format-spec/tools ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(qs_format_tests PRIVATE QuadStack::qs OpenSSL::Crypto GTest::gtest GTest::gtest_main)
qs_apply_options(qs_format_tests)
# The tests are parameterised by the vector manifests, read at run time: list them when
# ctest runs (PRE_TEST), so that a new vector is a new test without a rebuild.
gtest_discover_tests(qs_format_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS format)

# The vector and robustness tests once more under AddressSanitizer and
# UndefinedBehaviorSanitizer, inside this (Release) build: the libqs sources that file
# code uses are compiled into the test executable with the sanitizers (at -O1, without
# debug info, to keep the extra compile time small). libqs_sources.cmake takes the sources, include paths and
# link libraries from the quadstack target.
option(QS_FORMAT_SANITIZED_TESTS "Build and run the format tests under ASan + UBSan" ON)
if(QS_FORMAT_SANITIZED_TESTS)
  include(libqs_sources.cmake)
  add_executable(qs_format_asan_tests ${QS_LIBQS_SOURCES} test_vectors.cpp test_robustness.cpp)
  target_include_directories(qs_format_asan_tests PRIVATE ${QS_LIBQS_INCLUDES} ${PROJECT_SOURCE_DIR}/format-spec/tools)
  target_compile_definitions(qs_format_asan_tests PRIVATE ${qs_format_defs})
  target_link_libraries(qs_format_asan_tests PRIVATE ${QS_LIBQS_LINK} OpenSSL::Crypto GTest::gtest GTest::gtest_main)
  target_compile_features(qs_format_asan_tests PRIVATE cxx_std_20)
  qs_apply_options(qs_format_asan_tests)
  target_compile_options(qs_format_asan_tests PRIVATE -O1 -g0 -fsanitize=address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(qs_format_asan_tests PRIVATE -fsanitize=address,undefined)
  gtest_discover_tests(qs_format_asan_tests TEST_PREFIX sanitized. DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
                       PROPERTIES LABELS "format;sanitize" ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1")
endif()
