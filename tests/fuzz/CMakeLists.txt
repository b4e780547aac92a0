# libFuzzer target for the reader. libFuzzer needs clang, while the project builds with
# g++: the libqs sources and the target are compiled by custom commands that call
# clang++ directly (instrumented for fuzzing, ASan and UBSan), only when clang++ and its
# libFuzzer runtime (Debian: clang, libclang-rt-14-dev) are installed.
if(NOT QS_BUILD_FUZZERS)
  return()
endif()
find_program(QS_CLANGXX NAMES clang++ clang++-14)
if(QS_CLANGXX)
  execute_process(COMMAND ${QS_CLANGXX} -print-runtime-dir OUTPUT_VARIABLE qs_rt_dir OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
endif()
if(NOT QS_CLANGXX OR NOT EXISTS "${qs_rt_dir}/libclang_rt.fuzzer-${CMAKE_SYSTEM_PROCESSOR}.a")
  message(STATUS "libFuzzer targets skipped: clang++ with the libFuzzer runtime not found")
  return()
endif()

include(${PROJECT_SOURCE_DIR}/tests/format/libqs_sources.cmake)
set(flags -std=c++20 -O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
          -fno-omit-frame-pointer)
foreach(dir IN LISTS QS_LIBQS_INCLUDES)
  list(APPEND flags -I${dir})
endforeach()
set(objects)
foreach(src IN LISTS QS_LIBQS_SOURCES ITEMS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_reader.cpp)
  get_filename_component(name ${src} NAME_WE)
  set(obj ${CMAKE_CURRENT_BINARY_DIR}/clang/${name}.o)
  add_custom_command(OUTPUT ${obj}
                     COMMAND ${QS_CLANGXX} ${flags} -MD -MF ${obj}.d -c ${src} -o ${obj}
                     DEPENDS ${src} DEPFILE ${obj}.d
                     COMMENT "clang++ (fuzzing) ${name}.cpp" VERBATIM)
  list(APPEND objects ${obj})
endforeach()
set(fuzzer ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/qs_fuzz_reader)
add_custom_command(OUTPUT ${fuzzer}
                   COMMAND ${QS_CLANGXX} -fsanitize=fuzzer,address,undefined ${objects} ${QS_LIBQS_LINK_FILES}
                           -pthread -o ${fuzzer}
                   DEPENDS ${objects} COMMENT "Linking qs_fuzz_reader (clang++)" VERBATIM)
add_custom_target(qs_fuzz_reader ALL DEPENDS ${fuzzer})

if(QS_BUILD_TESTS)
  # About 60 s of fuzzing in every test run, seeded with the test vectors (valid and invalid).
  set(vectors ${PROJECT_SOURCE_DIR}/format-spec/vectors)
  add_test(NAME fuzz_reader
           COMMAND ${CMAKE_COMMAND} -DFUZZER=${fuzzer} -DSECONDS=60 -DCORPUS=${CMAKE_CURRENT_BINARY_DIR}/corpus
                   "-DSEEDS=${vectors};${vectors}/invalid" -DDICT=${CMAKE_CURRENT_SOURCE_DIR}/qs.dict
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  set_tests_properties(fuzz_reader PROPERTIES LABELS fuzz TIMEOUT 300)
endif()
