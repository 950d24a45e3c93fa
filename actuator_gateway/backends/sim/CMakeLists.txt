# hil::gateway_sim: the `sim` backend, drives as software models (no I/O).
add_library(hil_gateway_sim src/sim_backend.cpp)
add_library(hil::gateway_sim ALIAS hil_gateway_sim)
target_include_directories(hil_gateway_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_gateway_sim PUBLIC hil::gateway hil::config)
hil_warnings(hil_gateway_sim)
