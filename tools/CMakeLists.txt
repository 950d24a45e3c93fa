# Operator tools: the runner library and the `hil` command line (in-process and analysis
# without DDS; distributed runs with it), and the drive emulator.
add_subdirectory(runner)
add_subdirectory(recording)  # the SQLite recording (no DDS)
add_subdirectory(mcap)       # the MCAP writer (no DDS)
add_subdirectory(analyze)
if(HIL_WITH_DDS)
  add_subdirectory(bus)      # topics, echo, hz, status, target, estop, record, play
endif()
add_subdirectory(export)     # hil export, hil info (no DDS)
add_subdirectory(review)     # hil compare, plot, report (no DDS)
add_subdirectory(hil)
# Emulated drives for the gateway's modbus backend (no DDS).
add_subdirectory(drive_sim)
# The README's key tables from the parameter declarations (no DDS).
add_subdirectory(params)
