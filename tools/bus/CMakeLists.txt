# The bus commands of `hil` (topics, echo, hz, status, target, estop, record, play): each
# registers itself from its own file. Needs DDS.
add_library(hil_bus_cmd
  src/bus.cpp
  src/bus_commands.cpp
  src/topics_command.cpp
  src/echo_command.cpp
  src/hz_command.cpp
  src/status_command.cpp
  src/operator_commands.cpp
  src/record_command.cpp
  src/play_command.cpp
)
add_library(hil::bus_cmd ALIAS hil_bus_cmd)
target_include_directories(hil_bus_cmd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_bus_cmd PUBLIC hil::cli PRIVATE hil::dds hil::fields hil::recording hil::convert hil::controller)
hil_warnings(hil_bus_cmd)
