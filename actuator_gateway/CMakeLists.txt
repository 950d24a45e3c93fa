# hil::gateway: actuator gateway core (command validation, watchdog, SAFE, mapping,
# drive models) and its two backends: sim (software) and modbus (libmodbus, the only I/O).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET GLOBAL libmodbus)

add_library(hil_gateway
  src/drive_map.cpp
  src/drive_models.cpp
  src/gateway.cpp
  src/modbus_backend.cpp
  src/params.cpp
  src/registers.cpp
  src/sim_backend.cpp
)
add_library(hil::gateway ALIAS hil_gateway)
target_include_directories(hil_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_gateway PUBLIC hil::core hil::config Eigen3::Eigen PRIVATE PkgConfig::MODBUS)
hil_warnings(hil_gateway)

# The CiA 402 drive layer (hil::cia402), used by the field-bus backends.
add_subdirectory(cia402)

if(HIL_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
