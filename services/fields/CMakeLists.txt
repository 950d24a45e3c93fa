# hil::columns: a decoded sample's values, column kinds and units (no DDS), what the
# recording, echo and export share. hil::fields: every topic type of the topology
# flattened to those columns, and its serialized CDR bytes (IDL types, no participant).
add_library(hil_columns
  src/columns.cpp
)
add_library(hil::columns ALIAS hil_columns)
target_include_directories(hil_columns PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
hil_warnings(hil_columns)

if(HIL_WITH_DDS)
  add_library(hil_fields
    src/fields.cpp
  )
  add_library(hil::fields ALIAS hil_fields)
  target_include_directories(hil_fields PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(hil_fields PUBLIC hil::columns hil::idl)
  hil_warnings(hil_fields)
endif()
