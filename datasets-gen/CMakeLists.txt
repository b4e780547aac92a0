# datasets-gen: seeded synthetic layered volumes (qs::gen), used by `qs gen`, the tests
# and the benchmarks.
find_package(PNG REQUIRED)

add_library(qsgen STATIC
  src/gen.cpp
  src/model.cpp
  src/geology.cpp
  src/battery.cpp
  src/wing.cpp
  src/magnetic.cpp
  src/edge.cpp
  src/paperstats.cpp
  src/stats.cpp
  src/preview.cpp
)
add_library(QuadStack::gen ALIAS qsgen)
target_include_directories(qsgen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(qsgen PUBLIC QuadStack::qs PRIVATE PNG::PNG)
# Bit-reproducible output: no fused multiply-add contraction (x86-64 and AArch64 have
# no excess precision, so IEEE double + - * / sqrt round the same everywhere).
target_compile_options(qsgen PRIVATE -ffp-contract=off)
qs_apply_options(qsgen)
