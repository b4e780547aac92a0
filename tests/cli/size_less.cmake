# Checks that file A is smaller than files B and C together:
#   cmake -DA=one.qs -DB=part1.qs -DC=part2.qs -P size_less.cmake
file(SIZE "${A}" a)
file(SIZE "${B}" b)
file(SIZE "${C}" c)
math(EXPR bc "${b} + ${c}")
if(NOT a LESS bc)
  message(FATAL_ERROR "${A} is ${a} bytes, not smaller than ${B} and ${C} together (${b} + ${c} = ${bc})")
endif()
message(STATUS "${A}: ${a} bytes < ${b} + ${c} = ${bc} (${B}, ${C})")
