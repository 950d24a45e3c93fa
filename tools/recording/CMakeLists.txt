# hil::recording: the SQLite file of a recorded run (docs/recording.md), written by
# `hil record`, read by `hil play` and `hil export`. No DDS.
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 of the scenario text
add_library(hil_recording
  src/recording.cpp
)
add_library(hil::recording ALIAS hil_recording)
target_include_directories(hil_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_recording PUBLIC hil::columns PRIVATE SQLite::SQLite3 OpenSSL::Crypto)
hil_warnings(hil_recording)
