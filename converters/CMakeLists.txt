# Converters: raw volumes (+ JSON sidecar), the baseline representations, and the qs CLI.
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)

add_library(qsconvert STATIC
  raw/raw.cpp
)
add_library(QuadStack::convert ALIAS qsconvert)
target_include_directories(qsconvert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(qsconvert PUBLIC QuadStack::qs PRIVATE nlohmann_json::nlohmann_json)
qs_apply_options(qsconvert)

add_executable(qs
  cli/main.cpp
  cli/cli.cpp
  cli/report.cpp
  cli/cmd_convert.cpp
  cli/cmd_info.cpp
  cli/cmd_query.cpp
  cli/cmd_decode.cpp
  cli/cmd_validate.cpp
  cli/cmd_georef.cpp
  cli/world.cpp
  cli/cmd_gen.cpp
)
target_link_libraries(qs PRIVATE qsconvert qsgen CLI11::CLI11 nlohmann_json::nlohmann_json)
qs_apply_options(qs)
install(TARGETS qs RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
