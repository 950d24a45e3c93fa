# hil::core: sample types and attitude math shared by every core (no I/O).
add_library(hil_core
  src/attitude.cpp
  src/format.cpp
  src/cluster.cpp
  src/inertia.cpp
)
add_library(hil::core ALIAS hil_core)
target_include_directories(hil_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_core PUBLIC Eigen3::Eigen hil::config)
hil_warnings(hil_core)
