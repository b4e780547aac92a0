# renderer: the OpenGL 4.5 ray casters (qsgl) — the QuadStack ray caster on the file's
# sections and the dense-grid baseline, compute shaders embedded at build time — and the
# `qs view` / `qs render --backend gl` parts of the CLI.
# Built with QS_WITH_GL: cmake/QuadStackFeatures.cmake finds epoxy, GLFW and Dear ImGui.

set(qs_gl_shaders
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/common.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/heightfield.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/quadstack.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/dense.comp
)
set(qs_gl_embedded ${CMAKE_CURRENT_BINARY_DIR}/shaders_embedded.cpp)
add_custom_command(OUTPUT ${qs_gl_embedded}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${qs_gl_shaders}" -DOUT=${qs_gl_embedded}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${qs_gl_shaders} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding the GL shaders"
  VERBATIM)

add_library(qsgl STATIC
  src/context.cpp
  src/program.cpp
  src/raycaster.cpp
  src/headless.cpp
  ${qs_gl_embedded}
)
add_library(QuadStack::gl ALIAS qsgl)
target_include_directories(qsgl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(qsgl PUBLIC QuadStack::qs PRIVATE PkgConfig::EPOXY PkgConfig::GLFW)
# The camera frame and texels come from the CPU's inline kernel: same flags as libqs's.
set_source_files_properties(src/raycaster.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
qs_apply_options(qsgl)

# The CLI's GL parts: `qs view` (GLFW window, Dear ImGui panel) and `qs render --backend
# gl`. Dear ImGui is Debian's libimgui-dev, whose static library carries the GLFW and
# OpenGL 3 backends (imgui_impl_glfw.o, imgui_impl_opengl3.o with its own GL loader).
target_sources(qs PRIVATE ${PROJECT_SOURCE_DIR}/converters/cli/cmd_view.cpp)
target_link_libraries(qs PRIVATE qsgl PkgConfig::IMGUI PkgConfig::GLFW PkgConfig::EPOXY ${CMAKE_DL_LIBS})

# QuadStack GL vs dense GL on the synthetic families (renderer/README.md, "Measured").
if(QS_BUILD_BENCH)
  find_package(CLI11 REQUIRED)
  add_executable(qs_bench_gl bench/bench_gl.cpp)
  target_link_libraries(qs_bench_gl PRIVATE qsgl QuadStack::gen CLI11::CLI11)
  target_include_directories(qs_bench_gl PRIVATE ${PROJECT_SOURCE_DIR}/bench/include)
  qs_apply_options(qs_bench_gl)
endif()
