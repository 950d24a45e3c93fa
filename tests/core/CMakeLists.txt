hil_test(core_tests
  SOURCES test_attitude.cpp test_cluster.cpp
  LIBS hil::core hil::config
)
