# hil::mcap: the MCAP writer of `hil export --mcap` (MCAP is not packaged in Debian). No DDS.
add_library(hil_mcap
  src/writer.cpp
)
add_library(hil::mcap ALIAS hil_mcap)
target_include_directories(hil_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
hil_warnings(hil_mcap)
