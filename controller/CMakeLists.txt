# hil::controller: attitude law + GCMG steering core (no DDS, no I/O).
add_library(hil_controller
  src/gcmg_controller.cpp
)
add_library(hil::controller ALIAS hil_controller)
target_include_directories(hil_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_controller PUBLIC hil::core)
hil_warnings(hil_controller)
