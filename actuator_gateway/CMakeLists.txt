# hil::gateway: actuator gateway core (command validation, watchdog, drive models). No DDS.
add_library(hil_gateway
  src/gateway.cpp
  src/params.cpp
  src/sim_backend.cpp
)
add_library(hil::gateway ALIAS hil_gateway)
target_include_directories(hil_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_gateway PUBLIC hil::core hil::config Eigen3::Eigen)
hil_warnings(hil_gateway)

if(HIL_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
