# Operator tools: the runner library and the `hil` command line.
if(HIL_WITH_DDS)
  add_subdirectory(runner)
  add_subdirectory(analyze)
  add_subdirectory(hil)
endif()
# Emulated drives for the gateway's modbus backend (no DDS).
add_subdirectory(drive_sim)
