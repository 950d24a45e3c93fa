# hil::plant: spacecraft + CMG cluster dynamics cores (no DDS, no I/O).
add_library(hil_plant
  src/plant.cpp
  src/gcmg_plant.cpp
  src/cluster_plant.cpp
  src/sensors.cpp
)
add_library(hil::plant ALIAS hil_plant)
target_include_directories(hil_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_plant PUBLIC hil::core hil::run)
hil_warnings(hil_plant)
