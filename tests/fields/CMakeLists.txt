# hil::fields: every field of every topic type in its column, sequences of 0..16 entries,
# CDR round trips, and the decoder's members against idl/hil.idl.
hil_test(test_fields SOURCES test_fields.cpp LIBS hil::fields)
target_compile_definitions(test_fields PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
