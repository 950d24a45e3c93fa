# hil::runner: scenario loading, the in-process run, records and their figures.
add_library(hil_runner
  src/scenario.cpp
  src/in_process.cpp
  src/record.cpp
  src/process.cpp
  src/figures.cpp
  src/health.cpp
  src/output.cpp
)
add_library(hil::runner ALIAS hil_runner)
target_include_directories(hil_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_runner PUBLIC hil::plant hil::controller hil::gateway_backends hil::run hil::config
  PRIVATE hil::lockstep nlohmann_json::nlohmann_json)
hil_warnings(hil_runner)
