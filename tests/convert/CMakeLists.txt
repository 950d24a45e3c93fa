# IDL <-> core conversion: exact round trips, header fields, every refusal by field.
hil_test(test_convert SOURCES test_convert.cpp LIBS hil::convert)
