# hil::convert: IDL <-> core types, in one place.
add_library(hil_convert
  src/convert.cpp
)
add_library(hil::convert ALIAS hil_convert)
target_include_directories(hil_convert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_convert PUBLIC hil::idl hil::core)
hil_warnings(hil_convert)
