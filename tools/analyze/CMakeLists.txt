# `hil analyze`: singularity analysis of a scenario's cluster (the lead wires it into `hil`).
add_library(hil_analyze_cmd
  src/analyze_command.cpp
)
add_library(hil::analyze_cmd ALIAS hil_analyze_cmd)
target_include_directories(hil_analyze_cmd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_analyze_cmd PUBLIC hil::controller hil::runner hil::config)
hil_warnings(hil_analyze_cmd)
