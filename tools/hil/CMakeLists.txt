# `hil`: the operator's command line. Without DDS it runs scenarios in process and analyses them.
if(HIL_WITH_DDS)
  set(HIL_RUN_BACKEND distributed.cpp discovery_server_command.cpp)
else()
  set(HIL_RUN_BACKEND no_dds.cpp)
endif()
add_executable(hil
  main.cpp
  run_command.cpp
  ${HIL_RUN_BACKEND}
)
target_link_libraries(hil PRIVATE hil::runner hil::analyze_cmd hil::cli)
if(HIL_WITH_DDS)
  target_link_libraries(hil PRIVATE hil::dds hil::convert)
endif()
hil_warnings(hil)
