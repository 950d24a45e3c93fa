# hil::dds: participants per transport profile, streams, partitions, health, the run topology.
# Every case takes its own DDS domain from tests/support/test_domain.hpp and uses only 127.0.0.1.
hil_test(test_dds
  SOURCES test_participant.cpp test_health.cpp test_loaders.cpp test_topology.cpp test_timing.cpp test_sim_clock.cpp test_stall_guard.cpp
  LIBS hil::dds hil::convert
  PROPERTIES TIMEOUT 60)
target_compile_definitions(test_dds PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Discovery modes, the Fast DDS environment, the handshake's mismatch explanations
# (discovery servers on 127.0.0.1, ports 17100..17199).
hil_test(test_discovery
  SOURCES test_discovery.cpp
  LIBS hil::dds hil::config
  PROPERTIES TIMEOUT 90)

# User XML profiles: loaded profiles stay for a process's life, so their own executable.
hil_test(test_profiles
  SOURCES test_profiles.cpp
  LIBS hil::dds
  PROPERTIES TIMEOUT 60)
