# The reference decoder: plain C++, xxHash and liblzma (compressed sections), written from the specification alone
# (it neither includes nor links libqs).
add_executable(qs_ref_decode qs_ref_decode.cpp)
target_link_libraries(qs_ref_decode PRIVATE PkgConfig::XXHASH PkgConfig::LZMA)
qs_apply_options(qs_ref_decode)

if(QS_BUILD_TESTS)
  # One test per vector: a valid one must decode to the bytes libqs decodes and to the
  # manifest's SHA-256; an invalid one must be rejected with the manifest's error code.
  set(vec ${PROJECT_SOURCE_DIR}/format-spec/vectors)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/decoded)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${vec}/MANIFEST ${vec}/invalid/MANIFEST ${vec}/SAMPLES)
  # The manifests are read as lines with brackets taken out: CMake's list splitting keeps
  # a ';' inside unbalanced brackets (a description such as "bytes [0, 4)"), which would
  # merge every later line into one entry and drop its tests.
  function(qs_manifest_lines file out)
    file(READ ${file} text)
    string(REPLACE "[" "(" text "${text}")
    string(REPLACE "]" ")" text "${text}")
    string(REPLACE ";" "," text "${text}")
    string(REPLACE "\n" ";" lines "${text}")
    list(FILTER lines INCLUDE REGEX "^[^#]")
    set(${out} ${lines} PARENT_SCOPE)
  endfunction()
  qs_manifest_lines(${vec}/MANIFEST valid)
  foreach(line IN LISTS valid)
    if(NOT line MATCHES "^([^ ]+)\\.qs [0-9]+ [0-9]+ [0-9]+ u[0-9]+ ([0-9a-f]+) ")
      message(FATAL_ERROR "bad line in ${vec}/MANIFEST: ${line}")
    endif()
    add_test(NAME refdec_${CMAKE_MATCH_1}
             COMMAND ${CMAKE_COMMAND} -DREF=$<TARGET_FILE:qs_ref_decode> -DQS=$<TARGET_FILE:qs>
                     -DIN=${vec}/${CMAKE_MATCH_1}.qs -DSHA256=${CMAKE_MATCH_2} -DOUT=${out}/${CMAKE_MATCH_1}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_vector.cmake)
    set_tests_properties(refdec_${CMAKE_MATCH_1} PROPERTIES LABELS format)
  endforeach()
  # Files of several variables: every variable, by the reference decoder's --var K and by
  # `qs decode --var NAME`, to the VARIABLES hash.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${vec}/VARIABLES)
  set(variables)
  if(EXISTS ${vec}/VARIABLES)
    qs_manifest_lines(${vec}/VARIABLES variables)
  endif()
  foreach(line IN LISTS variables)
    if(NOT line MATCHES "^([^ ]+)\\.qs ([0-9]+) ([^ ]+) u[0-9]+ ([0-9a-f]+)$")
      message(FATAL_ERROR "bad line in ${vec}/VARIABLES: ${line}")
    endif()
    add_test(NAME refdec_${CMAKE_MATCH_1}_var${CMAKE_MATCH_2}
             COMMAND ${CMAKE_COMMAND} -DREF=$<TARGET_FILE:qs_ref_decode> -DQS=$<TARGET_FILE:qs>
                     -DIN=${vec}/${CMAKE_MATCH_1}.qs -DSHA256=${CMAKE_MATCH_4} -DVAR=${CMAKE_MATCH_2}
                     -DVARNAME=${CMAKE_MATCH_3} -DOUT=${out}/${CMAKE_MATCH_1}_var${CMAKE_MATCH_2}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_vector.cmake)
    set_tests_properties(refdec_${CMAKE_MATCH_1}_var${CMAKE_MATCH_2} PROPERTIES LABELS format)
  endforeach()
  # Planes too large to decode whole: the reference decoder's columns (and `qs sample`)
  # must give the voxels of SAMPLES.
  set(sampled)
  if(EXISTS ${vec}/SAMPLES)
    file(STRINGS ${vec}/SAMPLES sampled REGEX "^[^#]")
  endif()
  foreach(line IN LISTS sampled)
    if(NOT line MATCHES "^([^ ]+)\\.qs [0-9]+ [0-9]+ [0-9]+ u[0-9]+ ([0-9,=/]+) ")
      message(FATAL_ERROR "bad line in ${vec}/SAMPLES: ${line}")
    endif()
    string(REPLACE "/" ";" samples "${CMAKE_MATCH_2}")
    add_test(NAME refdec_${CMAKE_MATCH_1}
             COMMAND ${CMAKE_COMMAND} -DREF=$<TARGET_FILE:qs_ref_decode> -DQS=$<TARGET_FILE:qs>
                     -DIN=${vec}/${CMAKE_MATCH_1}.qs "-DSAMPLES=${samples}"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_vector.cmake)
    set_tests_properties(refdec_${CMAKE_MATCH_1} PROPERTIES LABELS format)
  endforeach()
  qs_manifest_lines(${vec}/invalid/MANIFEST invalid)
  foreach(line IN LISTS invalid)
    if(NOT line MATCHES "^([^ ]+)\\.qs ([0-9]+) ")
      message(FATAL_ERROR "bad line in ${vec}/invalid/MANIFEST: ${line}")
    endif()
    add_test(NAME refdec_invalid_${CMAKE_MATCH_1}
             COMMAND ${CMAKE_COMMAND} -DREF=$<TARGET_FILE:qs_ref_decode> -DIN=${vec}/invalid/${CMAKE_MATCH_1}.qs
                     -DCODE=${CMAKE_MATCH_2} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_vector.cmake)
    set_tests_properties(refdec_invalid_${CMAKE_MATCH_1} PROPERTIES LABELS format)
  endforeach()
endif()
