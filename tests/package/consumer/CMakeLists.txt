# A project outside the testbed that uses the installed package (tests/package runs it
# against a fresh `cmake --install` in a temporary prefix).
cmake_minimum_required(VERSION 3.20)
project(hil_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(hil 0.1 REQUIRED)
message(STATUS "hil ${hil_VERSION} from ${hil_DIR} (DDS: ${hil_WITH_DDS})")

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hil::plant hil::controller hil::gateway_backends hil::core hil::config hil::runner)
target_compile_definitions(consumer PRIVATE HIL_SCENARIO_DIR="${hil_SCENARIO_DIR}")
if(hil_WITH_DDS)
  target_link_libraries(consumer PRIVATE hil::dds hil::convert hil::idl)
  target_compile_definitions(consumer PRIVATE CONSUMER_WITH_DDS=1)
  target_include_directories(consumer PRIVATE ${HIL_TEST_SUPPORT_DIR})  # the tests' domain allocator
endif()
