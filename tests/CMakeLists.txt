# One folder of GoogleTest suites per component; integration suites need DDS.
foreach(suite core config plant controller physics gateway convert dds runner integration)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()
