# Timing of the steering laws, one plant step and the whole P1 run, against a plain Eigen
# JacobiSVD of the same Jacobian measured in the same run. Not a test (CI timing is noisy).
if(HIL_BUILD_BENCHMARKS)
  add_executable(hil-bench
    bench_steering.cpp
  )
  target_link_libraries(hil-bench PRIVATE hil::controller hil::plant hil::cli)
  if(TARGET hil::runner)
    target_link_libraries(hil-bench PRIVATE hil::runner)
    target_compile_definitions(hil-bench PRIVATE HIL_BENCH_WITH_RUNNER=1)
  endif()
  target_compile_definitions(hil-bench PRIVATE HIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../scenarios")
  hil_warnings(hil-bench)
endif()
