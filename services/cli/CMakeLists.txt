# hil::cli: what every executable shares on its command line (CLI11 set up one way,
# --version, the exit codes, one error style). No DDS.
# The git commit is taken at every build (a new commit shows in --version without a
# reconfigure); the file changes only when the commit does.
set(HIL_GIT_COMMIT_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.cpp)
set(HIL_GIT_COMMIT_ARGS -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${HIL_GIT_COMMIT_CPP}
    -P ${PROJECT_SOURCE_DIR}/cmake/HilGitCommit.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${HIL_GIT_COMMIT_ARGS})
add_custom_target(hil_git_commit
  COMMAND ${CMAKE_COMMAND} ${HIL_GIT_COMMIT_ARGS}
  BYPRODUCTS ${HIL_GIT_COMMIT_CPP}
  COMMENT "git commit for --version"
  VERBATIM)

add_library(hil_cli
  src/exit_codes.cpp
  src/program.cpp
  src/version.cpp
  ${HIL_GIT_COMMIT_CPP}
)
add_library(hil::cli ALIAS hil_cli)
add_dependencies(hil_cli hil_git_commit)
target_include_directories(hil_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_cli PUBLIC CLI11::CLI11)
set_source_files_properties(src/version.cpp PROPERTIES COMPILE_DEFINITIONS HIL_VERSION="${PROJECT_VERSION}")
hil_warnings(hil_cli)
