# hil-drive-sim: emulated CiA 402 drives over Modbus TCP on 127.0.0.1 or RTU on a serial line (tests, rehearsals).
# The bench (register banks and dynamics) is a library without I/O; main.cpp serves it.
add_library(hil_drive_sim
  src/bench.cpp
)
add_library(hil::drive_sim ALIAS hil_drive_sim)
target_include_directories(hil_drive_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_drive_sim PUBLIC hil::gateway hil::gateway_modbus hil::gateway_sim hil::cia402)
hil_warnings(hil_drive_sim)

add_executable(hil-drive-sim
  src/main.cpp
)
target_link_libraries(hil-drive-sim PRIVATE hil::drive_sim hil::gateway_backends hil::config hil::cli PkgConfig::MODBUS)
hil_warnings(hil-drive-sim)
