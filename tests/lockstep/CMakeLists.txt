# The lockstep sequencer on fake ports: ordering, duplicates, steps ahead, missing answers.
hil_test(lockstep_tests SOURCES test_sequencer.cpp LIBS hil::lockstep)
