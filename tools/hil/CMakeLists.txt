add_executable(hil
  main.cpp
  run_command.cpp
)
target_link_libraries(hil PRIVATE hil::runner hil::analyze_cmd hil::dds hil::convert)
hil_warnings(hil)
