# hil::config: strict YAML reading (every issue with file, key, expected, found) and
# parameters declared once (params.hpp: read, check and describe from one declaration).
add_library(hil_config
  src/config.cpp
  src/params.cpp
)
add_library(hil::config ALIAS hil_config)
target_include_directories(hil_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_config PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
hil_warnings(hil_config)
