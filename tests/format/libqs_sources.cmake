# libqs compiled once more into a test executable: the sanitizer build of tests/format and
# the fuzzer of tests/fuzz. Taken from the quadstack target, so that new sources follow.
# Sets:
#   QS_LIBQS_SOURCES     absolute paths of the target's sources that the file code needs
#   QS_LIBQS_INCLUDES    its include directories in the build tree
#   QS_LIBQS_LINK        what it links (targets and files), for target_link_libraries
#   QS_LIBQS_LINK_FILES  the same as files and flags, for a hand-written link command
# Imported targets are local to the folder that finds them: libqs's imported
# dependencies are found again here as libqs/CMakeLists.txt finds them (add a package
# here when libqs gains one).
find_package(PROJ CONFIG REQUIRED)

get_target_property(QS_LIBQS_SOURCES quadstack SOURCES)
get_target_property(qs_source_dir quadstack SOURCE_DIR)
# What reading, querying and writing files never calls (the build and the tiled build, lossy
# transforms, geodesy, layer surfaces, rendering) is left out to keep the extra compile time small (the SBR is
# in: the streaming decoder extracts one from a tree); any other source,
# including one added later, is compiled in.
list(FILTER QS_LIBQS_SOURCES EXCLUDE REGEX "^src/(build/.*|tiled_build|matching|source|geo|surface|lossy|render|render_quadstack)\\.cpp$")
list(TRANSFORM QS_LIBQS_SOURCES PREPEND ${qs_source_dir}/)

# $<BUILD_INTERFACE:x> -> x; other generator expressions (install interface) dropped.
function(qs_build_items out)
  set(items)
  foreach(item IN LISTS ARGN)
    if(item MATCHES "^\\$<BUILD_INTERFACE:(.*)>$")
      list(APPEND items ${CMAKE_MATCH_1})
    elseif(NOT item MATCHES "^\\$<")
      list(APPEND items ${item})
    endif()
  endforeach()
  set(${out} ${items} PARENT_SCOPE)
endfunction()

# Link items as files and flags: a target becomes its linker file (unless it is an
# interface library) followed by its own interface link items.
function(qs_link_files out)
  set(files)
  foreach(item IN LISTS ARGN)
    if(TARGET ${item})
      get_target_property(type ${item} TYPE)
      if(NOT type STREQUAL "INTERFACE_LIBRARY")
        list(APPEND files $<TARGET_LINKER_FILE:${item}>)
      endif()
      get_target_property(deps ${item} INTERFACE_LINK_LIBRARIES)
      if(deps)
        qs_build_items(deps ${deps})
        qs_link_files(sub ${deps})
        list(APPEND files ${sub})
      endif()
    else()
      list(APPEND files ${item})
    endif()
  endforeach()
  set(${out} ${files} PARENT_SCOPE)
endfunction()

get_target_property(qs_includes quadstack INCLUDE_DIRECTORIES)
qs_build_items(QS_LIBQS_INCLUDES ${qs_includes})
get_target_property(qs_link quadstack LINK_LIBRARIES)
qs_build_items(QS_LIBQS_LINK ${qs_link})
qs_link_files(QS_LIBQS_LINK_FILES ${QS_LIBQS_LINK})
