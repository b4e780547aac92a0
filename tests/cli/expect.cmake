# Runs a command and checks its exit code and output.
#   cmake -DCMD="qs;convert;a;b" -DRC=2 -DREGEX="does not exist" [-DNOFILE=path] -P expect.cmake
# NOFILE: a path that must not exist afterwards (nothing half-written).
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(NOT "${rc}" STREQUAL "${RC}")
  message(FATAL_ERROR "exit code ${rc}, expected ${RC}\n--- output ---\n${all}")
endif()
if(DEFINED REGEX AND NOT all MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}'\n--- output ---\n${all}")
endif()
if(DEFINED NOFILE AND EXISTS "${NOFILE}")
  message(FATAL_ERROR "'${NOFILE}' exists after a failed command")
endif()
message(STATUS "${all}")
