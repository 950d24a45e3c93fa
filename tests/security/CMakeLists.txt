# The lab keystore: made, then refused file by file (hil::security, no DDS).
hil_test(security_tests SOURCES test_keystore.cpp LIBS hil::security)
