ftsim_test(test_coproc_protocol SOURCES test_protocol.cpp DEPS ftsim::coproc)
