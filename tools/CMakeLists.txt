# Operator tools: the runner library and the `hil` command line (in-process and analysis
# without DDS; distributed runs with it), and the drive emulator.
add_subdirectory(runner)
add_subdirectory(analyze)
add_subdirectory(hil)
# Emulated drives for the gateway's modbus backend (no DDS).
add_subdirectory(drive_sim)
# The README's key tables from the parameter declarations (no DDS).
add_subdirectory(params)
