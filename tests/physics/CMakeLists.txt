hil_test(physics_tests
  SOURCES test_p1_gcmg.cpp ideal_loop.cpp test_p1_vscmg.cpp
  LIBS hil::plant hil::controller hil::config
)
target_compile_definitions(physics_tests PRIVATE
  HIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenarios")
hil_test(steering_p2_tests
  SOURCES test_steering_p2.cpp
  LIBS hil::controller
)
# P2 examples through the shipped scenarios and the real cores (in-process, no DDS).
hil_test(p2_scenario_tests
  SOURCES test_p2_scenarios.cpp
  LIBS hil::runner
)
target_compile_definitions(p2_scenario_tests PRIVATE
  HIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenarios")
