# One folder of GoogleTest suites per component. The cores, the in-process runner and the
# analysis build and test without DDS; the DDS, conversion and multi-process suites need it.
foreach(suite core config run lockstep plant controller physics gateway runner params cli package recording review security)
  add_subdirectory(${suite})
endforeach()
if(HIL_WITH_DDS)
  foreach(suite convert dds fields integration bustools deploy)
    add_subdirectory(${suite})
  endforeach()
endif()
