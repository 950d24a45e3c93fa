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
  # The modbus backend's realtime cycle against hil-drive-sim, against a raw request (no DDS).
  add_executable(hil-bench-modbus
    bench_modbus.cpp
  )
  target_link_libraries(hil-bench-modbus PRIVATE hil::gateway_backends hil::gateway_modbus hil::runner hil::config hil::cli yaml-cpp)
  target_compile_definitions(hil-bench-modbus PRIVATE HIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../scenarios")
  add_dependencies(hil-bench-modbus hil-drive-sim)
  hil_warnings(hil-bench-modbus)
  # The recorder: its cost per sample against a raw write, and a live 1 kHz run recorded.
  if(HIL_WITH_DDS)
    add_executable(hil-bench-recorder
      bench_recorder.cpp
    )
    target_link_libraries(hil-bench-recorder PRIVATE hil::fields hil::recording hil::runner hil::cli)
    target_compile_definitions(hil-bench-recorder PRIVATE HIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../scenarios")
    hil_warnings(hil-bench-recorder)
    # DDS-Security: round trip and lockstep step cost off / signed / encrypted.
    add_executable(hil-bench-security
      bench_security.cpp
      pingpong.cpp
    )
    target_link_libraries(hil-bench-security PRIVATE hil::dds hil::convert hil::runner hil::cli)
    target_compile_definitions(hil-bench-security PRIVATE HIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../scenarios")
    hil_warnings(hil-bench-security)
    # Round trips over SHM and UDP, realtime closed loop at 100 Hz and 1 kHz, lockstep speed.
    add_executable(hil-bench-dds
      bench_dds.cpp
      pingpong.cpp
    )
    target_link_libraries(hil-bench-dds PRIVATE hil::dds hil::convert hil::runner hil::cli nlohmann_json::nlohmann_json)
    target_compile_definitions(hil-bench-dds PRIVATE HIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../scenarios")
    hil_warnings(hil-bench-dds)
  endif()
endif()
