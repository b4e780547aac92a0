# Direct rendering on the CPU: every ray caster on the synthetic families (qs_bench_render).
find_package(CLI11 REQUIRED)
add_executable(qs_bench_render bench_render.cpp)
target_link_libraries(qs_bench_render PRIVATE qsrender QuadStack::gen CLI11::CLI11)
target_include_directories(qs_bench_render PRIVATE ${PROJECT_SOURCE_DIR}/bench/include)
qs_apply_options(qs_bench_render)
