# The bus tools across processes on private domains: record a lockstep run beside it and
# play it back (free and in lockstep to a fresh controller and gateway), a recorder killed
# with SIGKILL, echo and status seeing every process and a killed one as lost, target and
# estop, export read back (CSV; MCAP by npm's @mcap/core), bad input and damaged files.
set(HIL_BT_DEFS HIL_BIN_DIR="${CMAKE_BINARY_DIR}/bin" HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hil_test(test_bustools SOURCES test_bustools.cpp
  LIBS hil::runner hil::dds hil::fields hil::recording hil::review hil::controller hil::cli yaml-cpp nlohmann_json::nlohmann_json
  PROPERTIES TIMEOUT 180 LABELS integration COST 7)
target_compile_definitions(test_bustools PRIVATE ${HIL_BT_DEFS})
add_dependencies(test_bustools hil hil-plant hil-controller hil-gateway)

find_package(SQLite3 REQUIRED)  # a file that is SQLite but no recording
hil_test(test_bustools_bad_input SOURCES test_bad_input.cpp
  LIBS hil::runner hil::dds hil::recording hil::cli yaml-cpp SQLite::SQLite3
  PROPERTIES TIMEOUT 180 LABELS integration COST 8)
target_compile_definitions(test_bustools_bad_input PRIVATE ${HIL_BT_DEFS})
add_dependencies(test_bustools_bad_input hil hil-plant hil-controller hil-gateway)
