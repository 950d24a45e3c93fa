# cmake -DBUILD_DIR=... -DWORK_DIR=... -DCONSUMER_DIR=... [-DCXX=... -DLAUNCHER=... -DBUILD_TYPE=...]
#       -DWITH_DDS=ON|OFF -P run_consumer.cmake
# Installs the build into a fresh prefix, builds tests/package/consumer against it
# with find_package(hil), runs it, and checks what the prefix holds.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

set(expected bin/hil bin/hil-drive-sim bin/hil-bench lib/cmake/hil/hilConfig.cmake
    lib/cmake/hil/hilConfigVersion.cmake include/hil/plant/plant.hpp include/hil/cli/exit_codes.hpp
    share/hil/idl/hil.idl share/hil/scenarios/gcmg_roll90.yaml)
if(WITH_DDS)
  list(APPEND expected bin/hil-plant bin/hil-controller bin/hil-gateway include/hil/idl/hil.h
       include/hil/dds/participant.hpp)
endif()
foreach(f ${expected})
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "the install has no ${f}")
  endif()
endforeach()

# Only the prefix: no package registry, no source tree.
set(args -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${prefix} -DHIL_TEST_SUPPORT_DIR=${CONSUMER_DIR}/../../support
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_BUILD_TYPE=${BUILD_TYPE})
if(CXX)
  list(APPEND args -DCMAKE_CXX_COMPILER=${CXX})
endif()
if(LAUNCHER)
  list(APPEND args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run(${CMAKE_COMMAND} ${args})
string(FIND "${out}" "from ${prefix}/lib/cmake/hil" at)
if(at LESS 0)
  message(FATAL_ERROR "the consumer did not find hil in ${prefix}:\n${out}")
endif()
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer)
message(STATUS "${out}")
run(${prefix}/bin/hil --version)
message(STATUS "installed: ${out}")
