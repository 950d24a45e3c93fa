# hil::review: a run (folder or recording) as a table of signals, compared, drawn with
# gnuplot and written up; `hil compare`, `hil plot`, `hil report`. No DDS.
add_library(hil_review
  src/run_table.cpp
  src/compare.cpp
  src/plot.cpp
  src/report.cpp
)
add_library(hil::review ALIAS hil_review)
target_include_directories(hil_review PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_review PUBLIC hil::core PRIVATE hil::recording hil::cli nlohmann_json::nlohmann_json)
hil_warnings(hil_review)

add_library(hil_review_cmd
  src/review_commands.cpp
)
add_library(hil::review_cmd ALIAS hil_review_cmd)
target_include_directories(hil_review_cmd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_review_cmd PUBLIC hil::cli PRIVATE hil::review)
hil_warnings(hil_review_cmd)
