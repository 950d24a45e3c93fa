# hil::gateway: actuator gateway core (command validation, watchdog, SAFE, mapping,
# drive models, the backend registry type). No I/O, no field bus: the backends are their
# own targets under backends/ (sim, modbus), on the CiA 402 layer under cia402/.
add_library(hil_gateway
  src/backend_registry.cpp
  src/drive_map.cpp
  src/drive_models.cpp
  src/gateway.cpp
  src/params.cpp
)
add_library(hil::gateway ALIAS hil_gateway)
target_include_directories(hil_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_gateway PUBLIC hil::core hil::config hil::run Eigen3::Eigen)
hil_warnings(hil_gateway)

add_subdirectory(cia402)
add_subdirectory(backends)

if(HIL_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
