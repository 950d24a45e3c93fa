# The gateway's drive backends. THE REGISTRATION LINE: a backend NAME is its folder
# backends/NAME with a target hil_gateway_NAME that defines
# hil::gateway::NAME::backend() (its name, its section's declarations, checks and factory), plus its
# name in this list. The order is the order of gateway.backend's "one of ..." message.
set(HIL_GATEWAY_BACKENDS sim modbus)

set(decls "")
set(entries "")
foreach(b IN LISTS HIL_GATEWAY_BACKENDS)
  add_subdirectory(${b})
  string(APPEND decls "namespace ${b} {\nBackendInfo backend();\n}\n")
  list(APPEND entries "${b}::backend()")
endforeach()
list(JOIN entries ", " entries)
set(HIL_BACKEND_DECLARATIONS "${decls}")
set(HIL_BACKEND_ENTRIES "${entries}")
configure_file(backends.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/backends.cpp @ONLY)

# hil::gateway_backends: the registry of every backend above, the full parameter loader
# and the gateway factory (backends.hpp).
add_library(hil_gateway_backends ${CMAKE_CURRENT_BINARY_DIR}/backends.cpp)
add_library(hil::gateway_backends ALIAS hil_gateway_backends)
target_include_directories(hil_gateway_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_gateway_backends PUBLIC hil::gateway)
foreach(b IN LISTS HIL_GATEWAY_BACKENDS)
  target_link_libraries(hil_gateway_backends PUBLIC hil::gateway_${b})
endforeach()
hil_warnings(hil_gateway_backends)
