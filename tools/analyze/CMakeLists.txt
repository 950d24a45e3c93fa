# `hil analyze`: singularity analysis of a scenario's cluster (registers itself on `hil`).
add_library(hil_analyze_cmd
  src/analyze_command.cpp
)
add_library(hil::analyze_cmd ALIAS hil_analyze_cmd)
target_include_directories(hil_analyze_cmd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_analyze_cmd PUBLIC hil::controller hil::runner hil::config hil::cli PRIVATE nlohmann_json::nlohmann_json)
hil_warnings(hil_analyze_cmd)
