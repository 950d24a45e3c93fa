# hil::runner: scenario loading, summary/CSV/JSON records, the in-process run.
hil_test(test_runner
  SOURCES test_scenario.cpp test_record.cpp test_in_process.cpp test_figures.cpp
  LIBS hil::runner yaml-cpp nlohmann_json::nlohmann_json
  PROPERTIES TIMEOUT 60)
# The scenario tests read the shipped file from the source tree.
target_compile_definitions(test_runner PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
