# cmake -DGIT=... -DSCRIPT=.../HilGitCommit.cmake -DWORK_DIR=... -P git_commit_test.cmake
# The commit --version reports follows the tree at every build: a new commit, a changed
# tracked file (-dirty), and a tree outside git (unknown).
set(repo ${WORK_DIR}/repo)
set(out ${WORK_DIR}/git_commit.cpp)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${repo})

function(git)
  execute_process(COMMAND ${GIT} -C ${repo} -c user.name=test -c user.email=test@localhost
                          -c commit.gpgsign=false ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "git ${ARGN}: ${e}")
  endif()
  set(git_out "${o}" PARENT_SCOPE)
endfunction()

function(expect_commit source want)
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${source} -DOUT=${out} -P ${SCRIPT} RESULT_VARIABLE rc)
  file(READ ${out} text)
  if(NOT rc EQUAL 0 OR NOT text MATCHES "kGitCommit = \"${want}\"")
    message(FATAL_ERROR "expected commit '${want}', got:\n${text}")
  endif()
  message(STATUS "commit ${want}: ok")
endfunction()

expect_commit(${repo} unknown)  # not yet a repository
git(init -q)
file(WRITE ${repo}/a.txt "one\n")
git(add a.txt)
git(commit -q -m one)
git(rev-parse --short=7 HEAD)
expect_commit(${repo} ${git_out})

file(WRITE ${repo}/a.txt "two\n")
expect_commit(${repo} ${git_out}-dirty)
git(commit -q -am two)
git(rev-parse --short=7 HEAD)
set(second ${git_out})
expect_commit(${repo} ${second})
file(TIMESTAMP ${out} before "%s")
# An unchanged tree leaves the file alone (nothing rebuilds).
execute_process(COMMAND ${CMAKE_COMMAND} -E sleep 1.1)
expect_commit(${repo} ${second})
file(TIMESTAMP ${out} after "%s")
if(NOT before STREQUAL after)
  message(FATAL_ERROR "git_commit.cpp rewritten although the commit did not change")
endif()

# A directory inside a repository that is not its top: a tarball unpacked in a checkout.
file(MAKE_DIRECTORY ${repo}/unpacked)
expect_commit(${repo}/unpacked unknown)
