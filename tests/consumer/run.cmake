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
run("configuring the static libqs" ${CMAKE_COMMAND} -G Ninja -S "${SRC}" -B "${sbuild}" -DCMAKE_BUILD_TYPE=Release
    -DQS_SHARED=OFF -DQS_BUILD_TESTS=OFF -DQS_BUILD_BENCH=OFF -DQS_BUILD_RENDERER=OFF -DQS_BUILD_PYTHON=OFF
    -DQS_BUILD_FUZZERS=OFF ${launch})
run("building the static libqs" ${CMAKE_COMMAND} --build "${sbuild}" --target quadstack qsgeo)
file(REMOVE_RECURSE "${sprefix}")
run("installing the static libqs" ${CMAKE_COMMAND} --install "${sbuild}" --component libqs --prefix "${sprefix}")
file(GLOB shared_libs "${sprefix}/lib*/libquadstack*.so*")
if(shared_libs)
  message(FATAL_ERROR "the static install holds shared libraries: ${shared_libs}")
endif()
consume("${sprefix}" static)
