hil_test(plant_tests
  SOURCES test_plant.cpp test_plant_config.cpp test_models.cpp test_torque_input.cpp
  LIBS hil::plant hil::config
)
target_compile_definitions(plant_tests PRIVATE
  HIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenarios")
