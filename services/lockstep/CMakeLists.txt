# hil::lockstep: the lockstep protocol (clock and responders), written once. No DDS, no I/O.
add_library(hil_lockstep
  src/sequencer.cpp
)
add_library(hil::lockstep ALIAS hil_lockstep)
target_include_directories(hil_lockstep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
hil_warnings(hil_lockstep)
