add_executable(hil-gateway
  main.cpp
  gateway_service.cpp
)
target_link_libraries(hil-gateway PRIVATE hil::gateway_backends hil::dds hil::convert hil::lockstep hil::cli)
hil_warnings(hil-gateway)
