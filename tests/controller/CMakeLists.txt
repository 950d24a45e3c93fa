hil_test(controller_tests
  SOURCES test_controller.cpp test_controller_config.cpp test_steering.cpp test_analysis.cpp
    test_acceleration.cpp
  LIBS hil::controller hil::config hil::plant
)
target_compile_definitions(controller_tests PRIVATE
  HIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenarios")
