# For the CMake scripts of the tests (cmake -P): qs_parse(TEXT REGEX WHAT VAR...) sets each
# VAR to a group of REGEX matched in TEXT, in order, or fails with "bad WHAT: TEXT".
function(qs_parse text regex what)
  if(NOT text MATCHES "${regex}")
    message(FATAL_ERROR "bad ${what}: ${text}")
  endif()
  set(i 1)
  foreach(var IN LISTS ARGN)
    set(${var} "${CMAKE_MATCH_${i}}" PARENT_SCOPE)
    math(EXPR i "${i} + 1")
  endforeach()
endfunction()
