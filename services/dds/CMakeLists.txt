# hil::dds: the one place that creates participants, topics, readers and writers.
add_library(hil_dds
  src/participant.cpp
  src/directory.cpp
  src/mismatch.cpp
  src/topology.cpp
  src/service.cpp
  src/health.cpp
  src/app.cpp
  src/lab_security.cpp
  src/timing.cpp
  src/sim_clock.cpp
  src/stall_guard.cpp
)
add_library(hil::dds ALIAS hil_dds)
target_include_directories(hil_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_dds PUBLIC hil::idl hil::run hil::config hil::core fastrtps fastcdr PRIVATE hil::cli hil::convert PUBLIC hil::security)
hil_warnings(hil_dds)
