# hil::run: the run-wide settings every process reads (run and dds sections). No DDS:
# the in-process runner and the analysis tools read the same file without Fast DDS.
add_library(hil_run
  src/run_config.cpp
  src/dds_config.cpp
  src/partition.cpp
  src/shutdown.cpp
)
add_library(hil::run ALIAS hil_run)
target_include_directories(hil_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_run PUBLIC hil::config PRIVATE hil::security)
hil_warnings(hil_run)
