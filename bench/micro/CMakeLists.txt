# Micro-benchmarks of the hot paths (Google Benchmark, Debian libbenchmark-dev).
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

add_executable(bench_codec bench_codec.cpp)
target_include_directories(bench_codec PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(bench_codec PRIVATE QuadStack::qs benchmark::benchmark PkgConfig::ZSTD)
qs_apply_options(bench_codec)
