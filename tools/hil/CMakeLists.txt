# `hil`: the operator's command line. Without DDS it runs scenarios in process and analyses them.
if(HIL_WITH_DDS)
  set(HIL_RUN_BACKEND distributed.cpp discovery_server_command.cpp security_command.cpp)
else()
  set(HIL_RUN_BACKEND no_dds.cpp no_bus.cpp)
endif()
add_executable(hil
  main.cpp
  run_command.cpp
  ${HIL_RUN_BACKEND}
)
target_link_libraries(hil PRIVATE hil::runner hil::analyze_cmd hil::export_cmd hil::review_cmd hil::cli)
if(HIL_WITH_DDS)
  target_link_libraries(hil PRIVATE hil::dds hil::convert hil::bus_cmd hil::security)
else()
  # no_bus.cpp: the (empty) registration of the bus commands, declared in tools/bus.
  target_include_directories(hil PRIVATE ${PROJECT_SOURCE_DIR}/tools/bus/include)
endif()
hil_warnings(hil)
