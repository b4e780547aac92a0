# Benchmarks: micro-benchmarks of the hot paths (micro/) and the stand-alone measurement programs.
find_package(benchmark REQUIRED)

# Layer surfaces from the tree vs a dense decode; mesh sizes before/after simplification.
add_executable(qs_bench_surface bench_surface.cpp)
target_include_directories(qs_bench_surface PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(qs_bench_surface PRIVATE QuadStack::qs qsgis benchmark::benchmark)
qs_apply_options(qs_bench_surface)

add_subdirectory(micro)
add_subdirectory(render)

# Core figures of the library (bpv, build vs SBR, point and column queries).
add_executable(qs_bench_core core/bench_core.cpp)
target_link_libraries(qs_bench_core PRIVATE QuadStack::qs qsgen)
qs_apply_options(qs_bench_core)
