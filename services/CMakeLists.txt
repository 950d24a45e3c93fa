# Shared runtime. core and config build without DDS; dds and convert need Fast DDS.
add_subdirectory(core)
add_subdirectory(config)
if(HIL_WITH_DDS)
  add_subdirectory(dds)
endif()
