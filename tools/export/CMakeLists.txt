# `hil export` (CSV, MCAP) and `hil info` of a recording. No DDS.
add_library(hil_export_cmd
  src/export_command.cpp
)
add_library(hil::export_cmd ALIAS hil_export_cmd)
target_include_directories(hil_export_cmd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_export_cmd PUBLIC hil::cli PRIVATE hil::recording hil::mcap nlohmann_json::nlohmann_json)
hil_warnings(hil_export_cmd)
