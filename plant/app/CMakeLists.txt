add_executable(hil-plant
  main.cpp
  plant_service.cpp
  rejoin.cpp
)
target_link_libraries(hil-plant PRIVATE hil::plant hil::dds hil::convert hil::lockstep hil::cli)
hil_warnings(hil-plant)
