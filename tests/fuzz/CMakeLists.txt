# libFuzzer targets: the reader (qs_fuzz_reader) and rendering with surface extraction
# (qs_fuzz_render). libFuzzer needs clang, while the project builds with g++: the libqs
# sources and the targets are compiled by custom commands that call clang++ directly
# (instrumented for fuzzing, ASan and UBSan), only when clang++ and its libFuzzer runtime
# (Debian: clang, libclang-rt-14-dev) are installed. tests/fuzz/README.md: corpora and the
# long run.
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
# Each source compiled once (clang/NAME.o) and shared by the targets that need it.
function(qs_fuzz_objects out)
  set(objs)
  foreach(src IN LISTS ARGN)
    get_filename_component(name ${src} NAME_WE)
    set(obj ${CMAKE_CURRENT_BINARY_DIR}/clang/${name}.o)
    get_property(done GLOBAL PROPERTY qs_fuzz_obj_${name})
    if(NOT done)
      add_custom_command(OUTPUT ${obj}
                         COMMAND ${QS_CLANGXX} ${flags} -MD -MF ${obj}.d -c ${src} -o ${obj}
                         DEPENDS ${src} DEPFILE ${obj}.d
                         COMMENT "clang++ (fuzzing) ${name}.cpp" VERBATIM)
      set_property(GLOBAL PROPERTY qs_fuzz_obj_${name} TRUE)
    endif()
    list(APPEND objs ${obj})
  endforeach()
  set(${out} ${objs} PARENT_SCOPE)
endfunction()
# qs_fuzzer(NAME SOURCES...): bin/NAME, linked by clang++ with libFuzzer.
function(qs_fuzzer name)
  qs_fuzz_objects(objects ${ARGN})
  set(fuzzer ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/${name})
  add_custom_command(OUTPUT ${fuzzer}
                     COMMAND ${QS_CLANGXX} -fsanitize=fuzzer,address,undefined ${objects} ${QS_LIBQS_LINK_FILES}
                             -pthread -o ${fuzzer}
                     DEPENDS ${objects} COMMENT "Linking ${name} (clang++)" VERBATIM)
  add_custom_target(${name} ALL DEPENDS ${fuzzer})
endfunction()

# The reader: load checks, queries, full validation, serialize round trip.
qs_fuzzer(qs_fuzz_reader ${QS_LIBQS_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_reader.cpp)
# Rendering and surface extraction: the reader's sources and those of the ray caster and
# the layer surfaces.
get_target_property(qs_source_dir quadstack SOURCE_DIR)
set(qs_render_sources)
foreach(src render render_quadstack surface)
  list(APPEND qs_render_sources ${qs_source_dir}/src/${src}.cpp)
endforeach()
qs_fuzzer(qs_fuzz_render ${QS_LIBQS_SOURCES} ${qs_render_sources} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_render.cpp)

if(QS_BUILD_TESTS)
  set(vectors ${PROJECT_SOURCE_DIR}/format-spec/vectors)
  set(bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
  # Every run replays the committed, minimised corpora (corpus/*/, each input once: seconds),
  # so that what a long run found stays covered ...
  foreach(target reader render)
    add_test(NAME fuzz_replay_${target}
             COMMAND ${bin}/qs_fuzz_${target} -runs=0 -rss_limit_mb=2048 -timeout=10
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS fuzz TIMEOUT 120)
  endforeach()
  # ... and fuzzes for a short while, seeded with the test vectors (valid and invalid)
  # and the corpora; new inputs go to the build tree. The long run: tests/fuzz/README.md.
  add_test(NAME fuzz_reader
           COMMAND ${CMAKE_COMMAND} -DFUZZER=${bin}/qs_fuzz_reader -DSECONDS=60 -DCORPUS=${CMAKE_CURRENT_BINARY_DIR}/corpus
                   "-DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/reader;${vectors};${vectors}/invalid"
                   -DDICT=${CMAKE_CURRENT_SOURCE_DIR}/qs.dict -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  add_test(NAME fuzz_render
           COMMAND ${CMAKE_COMMAND} -DFUZZER=${bin}/qs_fuzz_render -DSECONDS=30
                   -DCORPUS=${CMAKE_CURRENT_BINARY_DIR}/corpus_render
                   "-DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/render;${vectors}"
                   -DDICT=${CMAKE_CURRENT_SOURCE_DIR}/qs.dict -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  set_tests_properties(fuzz_reader fuzz_render PROPERTIES LABELS fuzz TIMEOUT 300)
endif()
