# hil::dds: participants per transport profile, streams, partitions, health, the run topology.
# Every case uses its own DDS domain in 150..170 and only 127.0.0.1.
hil_test(test_dds
  SOURCES test_participant.cpp test_health.cpp test_loaders.cpp
  LIBS hil::dds hil::convert
  PROPERTIES TIMEOUT 60)
