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
