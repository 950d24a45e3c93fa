# The run and dds sections every process reads (hil::run, no DDS).
hil_test(test_run SOURCES test_run_config.cpp LIBS hil::run hil::config)
