# Shared runtime. cli, config, core, run, lockstep and security build without DDS; dds and convert need Fast DDS.
add_subdirectory(cli)
add_subdirectory(config)
add_subdirectory(core)
add_subdirectory(run)
add_subdirectory(lockstep)
add_subdirectory(security)  # the DDS-Security keystore (libcrypto)
add_subdirectory(fields)  # hil::columns always; hil::fields with DDS
if(HIL_WITH_DDS)
  add_subdirectory(dds)
  add_subdirectory(convert)
endif()
