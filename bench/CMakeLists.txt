# Benchmarks: micro-benchmarks of the hot paths (micro/).
add_subdirectory(micro)
