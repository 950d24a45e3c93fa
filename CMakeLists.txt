cmake_minimum_required(VERSION 3.20)
project(gcmg_hil VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Debug information (-g) in RelWithDebInfo/Debug builds. OFF drops only -g: GCC and Clang
# generate the same code with and without it. scripts/test.sh turns it off: with it the
# full build took 650 s and 3.7 GB on 2 cores, without it 396 s and 0.2 GB.
option(HIL_DEBUG_INFO "Compile with debug information (-g)" ON)
if(NOT HIL_DEBUG_INFO)
  foreach(config RELWITHDEBINFO DEBUG)
    string(REGEX REPLACE "(^| )-g[^ ]*" "" CMAKE_CXX_FLAGS_${config} "${CMAKE_CXX_FLAGS_${config}}")
  endforeach()
endif()

# Without DDS the cores and their unit tests still build (the math has no I/O).
option(HIL_WITH_DDS "Build the DDS services, executables and multi-process tests" ON)
option(HIL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HIL_BUILD_BENCHMARKS "Build the benchmark executables" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)             # command lines (hil::cli)
find_package(nlohmann_json 3.9 REQUIRED)  # summary.json, hil analyze --json
if(HIL_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
endif()
if(HIL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Warnings per target, as errors only where asked (CI keeps them visible).
function(hil_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
endfunction()

# hil_test(NAME SOURCES... LIBS ...): one GoogleTest executable, cases discovered by ctest.
function(hil_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  hil_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${T_PROPERTIES})
endfunction()

if(HIL_WITH_DDS)
  add_subdirectory(idl)
endif()
add_subdirectory(services)
foreach(component plant controller actuator_gateway)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
# The thin DDS services of each component (main.cpp + wiring), in */app
# (actuator_gateway/CMakeLists.txt adds its own).
if(HIL_WITH_DDS)
  foreach(component plant controller)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/app/CMakeLists.txt)
      add_subdirectory(${component}/app)
    endif()
  endforeach()
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)  # builds only with HIL_BUILD_BENCHMARKS
endif()
if(HIL_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# cmake --install: executables, libraries, headers, IDL, scenarios and find_package(hil).
include(cmake/HilInstall.cmake)
hil_install(
  LIBRARIES hil_core hil_config hil_cli hil_run hil_lockstep hil_plant hil_controller hil_gateway hil_cia402 hil_gateway_sim hil_gateway_modbus hil_gateway_backends hil_runner hil_security hil_idl hil_dds
    hil_convert
  EXECUTABLES hil hil-plant hil-controller hil-gateway hil-drive-sim hil-bench)
