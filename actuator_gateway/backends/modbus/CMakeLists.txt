# hil::gateway_modbus: the `modbus` backend, CiA 402 drives (hil::cia402) over Modbus TCP
# or RTU. The register layout and codec (registers.hpp) are public: hil-drive-sim serves
# the same layout with the same codec. The only gateway target that links libmodbus.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET GLOBAL libmodbus)
find_package(Threads REQUIRED)  # BusThreads: one per connection in realtime

add_library(hil_gateway_modbus
  src/bus_threads.cpp
  src/modbus_backend.cpp
  src/params.cpp
  src/registers.cpp
  src/transport.cpp
)
add_library(hil::gateway_modbus ALIAS hil_gateway_modbus)
target_include_directories(hil_gateway_modbus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_gateway_modbus PUBLIC hil::gateway hil::cia402 hil::config PRIVATE PkgConfig::MODBUS Threads::Threads)
hil_warnings(hil_gateway_modbus)
