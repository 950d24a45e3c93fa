# Actuator gateway core, DDS-free: command validation, watchdog, drive models, the CiA 402 layer.
hil_test(gateway_core_tests
  SOURCES test_gateway.cpp test_stepper.cpp test_gimbal.cpp test_mapping.cpp test_safety.cpp test_torque.cpp
          test_cia402.cpp test_position_jump.cpp
  LIBS hil::gateway_backends
)
# The YAML loader against the strict config reader and the shipped scenario.
hil_test(gateway_config_tests
  SOURCES test_params.cpp
  LIBS hil::gateway_backends hil::config
)
target_compile_definitions(gateway_config_tests PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# hil-drive-sim's bench (register banks, exceptions, lockstep stepping), no network.
hil_test(drive_sim_tests
  SOURCES test_drive_sim.cpp
  LIBS hil::drive_sim hil::gateway_backends
)
# The modbus backend's connection threads (one job per connection at once), no network.
hil_test(bus_threads_tests
  SOURCES test_bus_threads.cpp
  LIBS hil::gateway_backends
)
