# hil::controller: attitude laws + steering-law library + singularity analysis (no DDS, no I/O).
add_library(hil_controller
  src/steering.cpp
  src/acceleration.cpp
  src/params.cpp
  src/controller.cpp
  src/gcmg_controller.cpp
  src/vscmg_controller.cpp
  src/analysis.cpp
)
add_library(hil::controller ALIAS hil_controller)
target_include_directories(hil_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_controller PUBLIC hil::core hil::run)
hil_warnings(hil_controller)
