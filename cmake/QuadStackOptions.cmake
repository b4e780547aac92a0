# Warnings and sanitizers for QuadStack's own targets: qs_apply_options(target).
function(qs_apply_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers
    $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)  # GCC 12 false positive in std::string concatenation
  if(QS_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${QS_SANITIZE} -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=${QS_SANITIZE})
  endif()
endfunction()

if(QS_SANITIZE)
  # Everything we build (including tests and tools) links the sanitizer runtime.
  add_compile_options(-fsanitize=${QS_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${QS_SANITIZE})
endif()

# OpenVDB installs its find module (FindOpenVDB.cmake, which sets up TBB, Blosc, Boost)
# under lib/<multiarch>/cmake/OpenVDB or lib/cmake/OpenVDB of its prefix: put that folder
# on the module path, wherever the prefix is.
function(qs_add_openvdb_module_path)
  foreach(prefix IN LISTS CMAKE_PREFIX_PATH CMAKE_SYSTEM_PREFIX_PATH)
    foreach(dir lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB lib/cmake/OpenVDB lib64/cmake/OpenVDB)
      if(EXISTS "${prefix}/${dir}/FindOpenVDB.cmake")
        set(CMAKE_MODULE_PATH ${CMAKE_MODULE_PATH} "${prefix}/${dir}" PARENT_SCOPE)
        return()
      endif()
    endforeach()
  endforeach()
endfunction()

# A target with precompiled headers: ccache reuses its compilations only with sloppiness
# pch_defines,time_macros (ccache's manual, "Precompiled headers"). When the compiler
# launcher is ccache, the target's launcher sets that in ccache's environment.
function(qs_ccache_pch_launcher target)
  foreach(lang C CXX)
    set(launcher "${CMAKE_${lang}_COMPILER_LAUNCHER}")
    list(LENGTH launcher n)
    if(n EQUAL 1)
      get_filename_component(name "${launcher}" NAME)
      if(name STREQUAL "ccache")
        set_property(TARGET ${target} PROPERTY ${lang}_COMPILER_LAUNCHER
          ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros ${launcher})
      endif()
    endif()
  endforeach()
endfunction()
