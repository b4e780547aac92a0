# Installs QuadStack into a prefix, then configures, builds and runs the consumer project
# against it, twice: the build tree itself (shared libraries), and a static libqs built
# from the same sources (component libqs only), whose installed config must find the
# private dependencies of the static libraries (xxhash, PROJ, GeographicLib).
# Invoked by ctest with -DBIN=<build dir> -DSRC=<source dir> [-DLAUNCHER=<compiler launcher>].
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "${what} failed: ${rc}")
  endif()
endfunction()

function(consume prefix tag)
  set(build "${BIN}/_consumer/${tag}-consumer")
  run("configuring the ${tag} consumer" ${CMAKE_COMMAND} -G Ninja -S "${SRC}/tests/consumer" -B "${build}"
      -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
  run("building the ${tag} consumer" ${CMAKE_COMMAND} --build "${build}")
  run("the ${tag} consumer" "${build}/consumer")
endfunction()

set(prefix "${BIN}/_consumer/install")
run("install" ${CMAKE_COMMAND} --install "${BIN}" --prefix "${prefix}")
consume("${prefix}" shared)

set(sbuild "${BIN}/_consumer/static-build")
set(sprefix "${BIN}/_consumer/static-install")
set(launch)
if(LAUNCHER)
  set(launch -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER} -DCMAKE_C_COMPILER_LAUNCHER=${LAUNCHER})
endif()
# Configured with every optional feature off (cmake/QuadStackFeatures.cmake): the smallest
# build must still configure, and hold the CLI without the features' libraries; the CLI is
# built and names the absent features.
set(features VDB GIS NETCDF EMBREE GL TEXT PYTHON)
set(off)
foreach(f IN LISTS features)
  list(APPEND off -DQS_WITH_${f}=OFF)
endforeach()
# Compiled without optimisation (and with assertions): it checks what links and runs, not
# speed, and -O0 compiles in a fraction of the time.
run("configuring the static libqs" ${CMAKE_COMMAND} -G Ninja -S "${SRC}" -B "${sbuild}" -DCMAKE_BUILD_TYPE=Debug
    -DCMAKE_CXX_FLAGS_DEBUG=-O0 -DCMAKE_C_FLAGS_DEBUG=-O0
    -DQS_SHARED=OFF -DQS_BUILD_TESTS=OFF -DQS_BUILD_BENCH=OFF -DQS_BUILD_FUZZERS=OFF ${off} ${launch})
execute_process(COMMAND ${CMAKE_COMMAND} --build "${sbuild}" --target help OUTPUT_VARIABLE targets RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "listing the targets of the static build failed: ${rc}")
endif()
foreach(t quadstack qsgeo qsconvert qsrender qs)
  if(NOT targets MATCHES "(^|\n)${t}: ")
    message(FATAL_ERROR "the build with every feature off has no target ${t}")
  endif()
endforeach()
foreach(t qsgis qsnetcdf qsgl _core qsbench)
  if(targets MATCHES "(^|\n)${t}: ")
    message(FATAL_ERROR "the build with every feature off has the target ${t}")
  endif()
endforeach()
run("building the static libqs" ${CMAKE_COMMAND} --build "${sbuild}" --target quadstack qsgeo qs)
# The CLI of that build: each command of an absent feature fails with one line that names
# the feature and why it is absent, exit code 2 (tests/cli runs the same checks in any
# build that lacks a feature).
foreach(check "surface;GIS;QS_WITH_GIS" "mesh;GIS;QS_WITH_GIS" "view;GL;QS_WITH_GL" "bench;bench;QS_BUILD_BENCH")
  list(GET check 0 command)
  list(GET check 1 feature)
  list(GET check 2 option)
  execute_process(COMMAND "${sbuild}/bin/qs" ${command} a.qs RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(want "^qs: error: qs ${command} needs the ${feature} feature; this qs was built without [^\n]*${option}=OFF[;)][^\n]*\n$")
  if(NOT rc EQUAL 2 OR NOT err MATCHES "${want}" OR out)
    message(FATAL_ERROR "qs ${command} in the build with every feature off: exit code ${rc}, expected 2 and one line "
                        "matching '${want}'\n--- stdout ---\n${out}\n--- stderr ---\n${err}")
  endif()
endforeach()
# An option of an absent feature says so in one line as well.
execute_process(COMMAND "${sbuild}/bin/qs" render a.qs -o a.png --legend RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR out OR NOT err MATCHES
   "^qs: error: qs render --legend needs the TEXT feature; this qs was built without [^\n]*QS_WITH_TEXT=OFF[)]\n$")
  message(FATAL_ERROR "qs render --legend in the build with every feature off: exit code ${rc}, expected 2 and one "
                      "line naming the TEXT feature\n--- stdout ---\n${out}\n--- stderr ---\n${err}")
endif()
file(REMOVE_RECURSE "${sprefix}")
run("installing the static libqs" ${CMAKE_COMMAND} --install "${sbuild}" --component libqs --prefix "${sprefix}")
file(GLOB shared_libs "${sprefix}/lib*/libquadstack*.so*")
if(shared_libs)
  message(FATAL_ERROR "the static install holds shared libraries: ${shared_libs}")
endif()
# libqs itself links Threads and xxhash only, whatever the features.
file(GLOB_RECURSE targets_files "${sprefix}/*/QuadStackTargets.cmake")
file(READ "${targets_files}" exported)
string(REGEX MATCH "set_target_properties\\(QuadStack::qs PROPERTIES[^)]*INTERFACE_LINK_LIBRARIES \"([^\"]*)\"" _
       "${exported}")
set(qs_links "${CMAKE_MATCH_1}")
string(REGEX REPLACE "\\\\?\\$<LINK_ONLY:([^>]*)>" "\\1" qs_links "${qs_links}")  # as written: \$<LINK_ONLY:X>
cmake_policy(SET CMP0007 NEW)  # empty elements are elements
list(FILTER qs_links EXCLUDE REGEX "^$")
if(NOT qs_links MATCHES "Threads::Threads" OR NOT qs_links MATCHES "XXHASH" OR NOT qs_links MATCHES "LZMA")
  message(FATAL_ERROR "QuadStack::qs links '${qs_links}': expected Threads, xxhash and liblzma")
endif()
foreach(lib IN LISTS qs_links)
  if(NOT lib MATCHES "^(Threads::Threads|PkgConfig::QuadStack_XXHASH|PkgConfig::QuadStack_LZMA)$")
    message(FATAL_ERROR "QuadStack::qs links ${lib} (libqs depends on Threads, xxhash and liblzma only)")
  endif()
endforeach()
consume("${sprefix}" static)
