# hil::review without DDS: a run folder read back, two in-process runs compared (equal,
# one perturbed, a different step), figures drawn by gnuplot, the HTML report, and the
# hil compare / plot / report command lines (exit codes, one-line refusals).
hil_test(test_review
  SOURCES test_review.cpp
  LIBS hil::review hil::runner hil::cli
  PROPERTIES TIMEOUT 120)
target_compile_definitions(test_review PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HIL_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(test_review hil)
