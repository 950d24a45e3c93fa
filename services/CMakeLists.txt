# Shared runtime. config and core build without DDS; dds and convert need Fast DDS.
add_subdirectory(config)
add_subdirectory(core)
if(HIL_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
