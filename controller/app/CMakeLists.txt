add_executable(hil-controller
  main.cpp
  controller_service.cpp
)
target_link_libraries(hil-controller PRIVATE hil::controller hil::dds hil::convert hil::lockstep hil::cli)
hil_warnings(hil-controller)
