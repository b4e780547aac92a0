# qs_make_vectors: regenerates format-spec/vectors on purpose (never run by the tests).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_executable(qs_make_vectors make_vectors.cpp hexdump.cpp)
target_link_libraries(qs_make_vectors PRIVATE QuadStack::qs OpenSSL::Crypto PkgConfig::LZMA)
qs_apply_options(qs_make_vectors)

# qs_format_bench: load time and section sizes of large files (measurements only).
add_executable(qs_format_bench format_bench.cpp)
target_link_libraries(qs_format_bench PRIVATE QuadStack::qs)
qs_apply_options(qs_format_bench)
