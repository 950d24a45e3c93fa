# Strict YAML reader: every kind of bad input, listed all at once.
hil_test(test_config SOURCES test_config.cpp test_params.cpp LIBS hil::config)
# The scenario test reads the shipped file from the source tree.
target_compile_definitions(test_config PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
