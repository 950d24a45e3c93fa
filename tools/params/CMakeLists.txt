# hil-params: the README's scenario key tables, generated from the parameter declarations
# (and checked against them by ctest). The catalog lists every declared section.
add_library(hil_params_catalog
  src/catalog.cpp
)
add_library(hil::params_catalog ALIAS hil_params_catalog)
target_include_directories(hil_params_catalog PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_params_catalog PUBLIC hil::runner hil::config)
hil_warnings(hil_params_catalog)

add_executable(hil-params
  src/main.cpp
)
target_link_libraries(hil-params PRIVATE hil::params_catalog)
hil_warnings(hil-params)
