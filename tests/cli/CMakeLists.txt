# Every executable's command line: --help, --version, unknown options, missing values,
# bad numbers, --opt=value; exit codes and the one-line reason on stderr. Also the
# exit-code table against the README, and the build-time git commit of --version.
set(HIL_CLI_EXECUTABLES hil hil-drive-sim)
foreach(exe hil-bench hil-bench-modbus hil-plant hil-controller hil-gateway)
  if(TARGET ${exe})
    list(APPEND HIL_CLI_EXECUTABLES ${exe})
  endif()
endforeach()
hil_test(test_cli SOURCES test_cli.cpp LIBS hil::cli hil::runner nlohmann_json::nlohmann_json
  PROPERTIES TIMEOUT 60)
string(REPLACE ";" "," HIL_CLI_EXECUTABLES_CSV "${HIL_CLI_EXECUTABLES}")
target_compile_definitions(test_cli PRIVATE HIL_BIN_DIR="${CMAKE_BINARY_DIR}/bin" HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HIL_CLI_EXECUTABLES="${HIL_CLI_EXECUTABLES_CSV}")
add_dependencies(test_cli ${HIL_CLI_EXECUTABLES})

# cmake/HilGitCommit.cmake in a scratch repository: a new commit shows without a reconfigure.
find_program(GIT git)
if(GIT)
  add_test(NAME cli_git_commit_at_build_time
    COMMAND ${CMAKE_COMMAND} -DGIT=${GIT} -DSCRIPT=${PROJECT_SOURCE_DIR}/cmake/HilGitCommit.cmake
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/git-commit-test -P ${CMAKE_CURRENT_SOURCE_DIR}/git_commit_test.cmake)
  set_tests_properties(cli_git_commit_at_build_time PROPERTIES TIMEOUT 60)
endif()
