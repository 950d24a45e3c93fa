# Multi-process tests: the real executables as separate processes on private domains.
# COST: about the seconds of an executable's longest case on a 2-core host, so that ctest -j
# starts the long ones first even without Testing/Temporary/CTestCostData.txt (a clean clone).
set(HIL_IT_DEFS HIL_BIN_DIR="${CMAKE_BINARY_DIR}/bin" HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

hil_test(test_multiprocess SOURCES test_multiprocess.cpp LIBS hil::runner hil::dds yaml-cpp
  PROPERTIES TIMEOUT 120 LABELS integration COST 6)
target_compile_definitions(test_multiprocess PRIVATE ${HIL_IT_DEFS})

hil_test(test_bad_input SOURCES test_bad_input.cpp LIBS hil::runner hil::dds hil::convert yaml-cpp
  PROPERTIES TIMEOUT 120 LABELS integration)
target_compile_definitions(test_bad_input PRIVATE ${HIL_IT_DEFS})

# The executables must exist before these tests run.
add_dependencies(test_multiprocess hil hil-plant hil-controller hil-gateway)
add_dependencies(test_bad_input hil hil-plant hil-controller hil-gateway)

hil_test(test_realtime SOURCES test_realtime.cpp LIBS hil::runner yaml-cpp
  PROPERTIES TIMEOUT 150 LABELS integration RUN_SERIAL TRUE COST 21)
target_compile_definitions(test_realtime PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_realtime hil hil-plant hil-controller hil-gateway)

# The gateway against hil-drive-sim over Modbus TCP on 127.0.0.1 (ports 15120-15139; domains from the allocator).
hil_test(test_gateway_modbus SOURCES test_gateway_modbus.cpp LIBS hil::runner hil::dds hil::convert hil::gateway_backends yaml-cpp
  PROPERTIES TIMEOUT 120 LABELS integration COST 4)
target_compile_definitions(test_gateway_modbus PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_gateway_modbus hil hil-plant hil-controller hil-gateway hil-drive-sim)

# The same over Modbus RTU on a socat pty pair; skipped without socat.
hil_test(test_gateway_modbus_rtu SOURCES test_gateway_modbus_rtu.cpp LIBS hil::runner hil::dds hil::convert hil::gateway_backends yaml-cpp
  PROPERTIES TIMEOUT 120 LABELS integration)
target_compile_definitions(test_gateway_modbus_rtu PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_gateway_modbus_rtu hil hil-plant hil-controller hil-gateway hil-drive-sim)

# Gateway safety across processes: SIGKILLed controller (realtime, so alone), bad commands and e-stop at the drives.
hil_test(test_gateway_safety SOURCES test_gateway_safety.cpp LIBS hil::runner hil::dds hil::convert hil::gateway_backends yaml-cpp
  PROPERTIES TIMEOUT 120 LABELS integration RUN_SERIAL TRUE COST 3)
target_compile_definitions(test_gateway_safety PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_gateway_safety hil hil-plant hil-controller hil-gateway hil-drive-sim)

# A SIGKILLed plant restarted into a running realtime bench, and one that never comes back; alone.
hil_test(test_rejoin SOURCES test_rejoin.cpp LIBS hil::runner hil::dds hil::convert hil::cli hil::gateway_backends yaml-cpp
  PROPERTIES TIMEOUT 150 LABELS integration RUN_SERIAL TRUE COST 25)
target_compile_definitions(test_rejoin PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_rejoin hil hil-plant hil-controller hil-gateway)

# Faults at the drives (SIGKILLed gateway, emulator killed and restarted, wrong unit id,
# absent emulator), with the emulator's registers read over Modbus (ports 15140-15143);
# realtime, so alone.
hil_test(test_gateway_faults SOURCES test_gateway_faults.cpp
  LIBS hil::runner hil::dds hil::convert hil::gateway_backends yaml-cpp PkgConfig::MODBUS
  PROPERTIES TIMEOUT 150 LABELS integration RUN_SERIAL TRUE COST 3)
target_compile_definitions(test_gateway_faults PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_gateway_faults hil hil-plant hil-controller hil-gateway hil-drive-sim)

# The realtime Modbus rehearsal against the lockstep sim result (port 15144); alone.
hil_test(test_gateway_modbus_realtime SOURCES test_gateway_modbus_realtime.cpp LIBS hil::runner hil::dds hil::convert hil::gateway_backends yaml-cpp
  PROPERTIES TIMEOUT 150 LABELS integration RUN_SERIAL TRUE COST 21)
target_compile_definitions(test_gateway_modbus_realtime PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_gateway_modbus_realtime hil hil-plant hil-controller hil-gateway hil-drive-sim)

# The modbus backend's realtime cycle in process against hil-drive-sim: requests per cycle
# by layout and function 23, feedback read, function 23 refused (ports 15152-15153).
hil_test(test_gateway_modbus_cycle SOURCES test_gateway_modbus_cycle.cpp LIBS hil::runner hil::dds hil::convert hil::gateway_backends hil::cli yaml-cpp
  PROPERTIES TIMEOUT 120 LABELS integration COST 3)
target_compile_definitions(test_gateway_modbus_cycle PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_gateway_modbus_cycle hil-drive-sim)

# Deployment: partition mismatch named, hil run --external and --peer.
hil_test(test_deploy SOURCES test_deploy.cpp LIBS hil::runner hil::dds yaml-cpp
  PROPERTIES TIMEOUT 180 LABELS integration COST 4)
target_compile_definitions(test_deploy PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_deploy hil hil-plant hil-controller hil-gateway)

# Fault injection through hil run: each process killed or stopped, in lockstep and realtime;
# a full output disk (a tmpfs, root only); two runs on one partition; 8 concurrent runs on one
# domain. Alone (realtime, and 24 processes).
hil_test(test_fault_injection SOURCES test_fault_injection.cpp LIBS hil::runner hil::dds yaml-cpp
  PROPERTIES TIMEOUT 300 LABELS integration RUN_SERIAL TRUE COST 6)
target_compile_definitions(test_fault_injection PRIVATE ${HIL_IT_DEFS})
add_dependencies(test_fault_injection hil hil-plant hil-controller hil-gateway)
# Only the realtime cases and the concurrent runs need the machine alone: the lockstep
# and in-process cases wait for steps, never for the wall clock (a stopped peer is noticed by
# its 1 s step timeout), and run beside other tests. gtest_discover_tests gives every case
# the executable's properties, so a ctest include read after its list lifts RUN_SERIAL from
# those cases by name (the names hold a build-dependent GetParam() dump).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_fault_injection_not_serial.cmake
  "set(tests_file \"${CMAKE_CURRENT_BINARY_DIR}/test_fault_injection[1]_tests.cmake\")\n" [=[
if(EXISTS "${tests_file}")
  file(READ "${tests_file}" text)
  # Brackets would stop a CMake list from splitting: the names have none, the syntax does.
  string(REPLACE "[" "{LB}" text "${text}")
  string(REPLACE "]" "{RB}" text "${text}")
  string(REGEX MATCHALL "add_test\\({LB}=*{LB}[^{]*{RB}" adds "${text}")
  foreach(add IN LISTS adds)
    string(REGEX REPLACE "^add_test\\({LB}=*{LB}(.*){RB}$" "\\1" name "${add}")
    if(name MATCHES "/Lockstep_|^DeclaredFaults\\.|^OutputFault\\.|^BenchesApart\\.ASecondRun")
      set_tests_properties("${name}" PROPERTIES RUN_SERIAL FALSE)
    endif()
  endforeach()
endif()
]=])
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/test_fault_injection_not_serial.cmake)

# DDS-Security across processes: a keystore made with hil security, a secured run equal to
# the unsecured one, intruders and wrong roles at the drives (Modbus ports 15150-15151),
# bad keystores refused with their file and reason, operator tools with an identity.
hil_test(test_security SOURCES test_security.cpp
  LIBS hil::runner hil::dds hil::convert hil::gateway_backends hil::security hil::cli yaml-cpp
  PROPERTIES TIMEOUT 180 LABELS integration RESOURCE_LOCK dds_security)  # docs/fastdds.md#security-handshake-stall
target_compile_definitions(test_security PRIVATE ${HIL_IT_DEFS})
# The intruder: a participant without an identity, in a process of its own.
add_executable(hil-test-intruder intruder.cpp)
target_link_libraries(hil-test-intruder PRIVATE hil::dds hil::convert)
hil_warnings(hil-test-intruder)
add_dependencies(test_security hil hil-plant hil-controller hil-gateway hil-drive-sim hil-test-intruder)
