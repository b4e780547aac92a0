# Micro-benchmarks of the hot paths (Google Benchmark, Debian libbenchmark-dev).
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

add_executable(bench_codec bench_codec.cpp)
target_include_directories(bench_codec PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(bench_codec PRIVATE QuadStack::qs benchmark::benchmark PkgConfig::ZSTD)
qs_apply_options(bench_codec)

# Point sample of every representation, column queries and the merge's matching.
add_executable(bench_queries bench_queries.cpp)
target_link_libraries(bench_queries PRIVATE qsconvert qsgen benchmark::benchmark)
qs_apply_options(bench_queries)
