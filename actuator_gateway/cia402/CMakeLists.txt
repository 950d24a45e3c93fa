# hil::cia402: the CiA 402 drive layer (objects, device-control state machine on both
# sides, velocity drive over an object-dictionary transport). No DDS, no I/O.
add_library(hil_cia402
  src/drive.cpp
  src/objects.cpp
)
add_library(hil::cia402 ALIAS hil_cia402)
target_include_directories(hil_cia402 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_cia402 PUBLIC hil::gateway)
hil_warnings(hil_cia402)
