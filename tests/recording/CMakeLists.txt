# The recording (SQLite) and the MCAP writer, without DDS: rows and metadata read back,
# NaN kept, refusals (not a recording, newer format, existing file), a writer killed with
# SIGKILL, truncated and corrupted files read up to the damage; MCAP files read by
# npm's @mcap/core (scripts/install-test-tools.sh installs it; skipped with the reason without it).
hil_test(test_recording SOURCES test_recording.cpp LIBS hil::recording)
hil_test(test_mcap SOURCES test_mcap.cpp LIBS hil::mcap nlohmann_json::nlohmann_json)
target_compile_definitions(test_mcap PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
