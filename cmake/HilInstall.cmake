# The install rules and the CMake package, in one place (the component CMakeLists.txt
# files stay as they are). `cmake --install build --prefix P` puts
#   P/bin                the executables
#   P/lib                the libraries (static)
#   P/include            the public headers (hil/...), the generated IDL headers (hil/idl)
#   P/share/hil/idl      the IDL, P/share/hil/scenarios the scenarios
#   P/lib/cmake/hil      hilConfig.cmake: find_package(hil) gives hil::plant, hil::controller, ...
#
# hil_install(LIBRARIES target... EXECUTABLES target...): names that are not targets
# in this build (the DDS ones with -DHIL_WITH_DDS=OFF) are skipped. The libraries each
# listed one links (hil_run, hil_cli, ...) are installed and exported with it, so a
# static library's consumers link everything it needs.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The non-imported targets `target` links, directly or through others (aliases resolved).
function(_hil_link_closure target out)
  set(seen ${${out}})
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    get_target_property(real ${t} ALIASED_TARGET)
    if(real)
      set(t ${real})
    endif()
    get_target_property(imported ${t} IMPORTED)
    if(imported OR t IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(libs ${t} INTERFACE_LINK_LIBRARIES)
    if(NOT libs)
      continue()
    endif()
    foreach(lib ${libs})
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
      if(TARGET ${lib})
        list(APPEND todo ${lib})
      endif()
    endforeach()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

# The include directories of `target` as $<BUILD_INTERFACE:...> (they are absolute paths
# in this tree); their headers are installed under include/ (a source tree's include/hil/...)
# or include/hil/NAME (generated headers in the build tree, e.g. fastddsgen's hil.h),
# which the installed target then uses.
function(_hil_install_headers target name)
  foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs ${target} ${prop})
    if(NOT dirs)
      continue()
    endif()
    set(wrapped)
    foreach(dir ${dirs})
      if(dir MATCHES "^\\$<")  # already a generator expression: the component decided
        list(APPEND wrapped "${dir}")
        continue()
      endif()
      list(APPEND wrapped "$<BUILD_INTERFACE:${dir}>")
      if(NOT prop STREQUAL "INTERFACE_INCLUDE_DIRECTORIES")
        continue()  # the same directories, listed again as SYSTEM
      endif()
      string(FIND "${dir}/" "${PROJECT_BINARY_DIR}/" in_build)
      if(in_build EQUAL 0)
        set(dest ${CMAKE_INSTALL_INCLUDEDIR}/hil/${name})
        list(APPEND wrapped "$<INSTALL_INTERFACE:${dest}>")
      else()
        set(dest ${CMAKE_INSTALL_INCLUDEDIR})
      endif()
      install(DIRECTORY ${dir}/ DESTINATION ${dest} FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
    endforeach()
    set_target_properties(${target} PROPERTIES ${prop} "${wrapped}")
  endforeach()
endfunction()

function(hil_install)
  cmake_parse_arguments(I "" "" "LIBRARIES;EXECUTABLES" ${ARGN})
  set(libraries)
  foreach(t ${I_LIBRARIES})
    if(TARGET ${t})
      _hil_link_closure(${t} libraries)
    endif()
  endforeach()
  foreach(t ${libraries})
    string(REGEX REPLACE "^hil_" "" name ${t})
    set_target_properties(${t} PROPERTIES EXPORT_NAME ${name})  # hil_plant -> hil::plant
    _hil_install_headers(${t} ${name})
  endforeach()
  install(TARGETS ${libraries} EXPORT hilTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

  set(executables)
  foreach(t ${I_EXECUTABLES})
    if(TARGET ${t})
      list(APPEND executables ${t})
    endif()
  endforeach()
  install(TARGETS ${executables} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

  set(HIL_INSTALL_IDLDIR ${CMAKE_INSTALL_DATADIR}/hil/idl)
  set(HIL_INSTALL_SCENARIODIR ${CMAKE_INSTALL_DATADIR}/hil/scenarios)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/idl/ DESTINATION ${HIL_INSTALL_IDLDIR} FILES_MATCHING PATTERN "*.idl")
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${HIL_INSTALL_SCENARIODIR})

  set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/hil)
  install(EXPORT hilTargets NAMESPACE hil:: DESTINATION ${config_dir})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/hilConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/package/hilConfig.cmake
                                INSTALL_DESTINATION ${config_dir}
                                PATH_VARS HIL_INSTALL_IDLDIR HIL_INSTALL_SCENARIODIR)
  # 0.x: a minor version may break the interface.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/hilConfigVersion.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/package/hilConfig.cmake ${PROJECT_BINARY_DIR}/package/hilConfigVersion.cmake
          DESTINATION ${config_dir})
endfunction()
