ftsim_test(test_timing SOURCES test_event_queue.cpp DEPS ftsim::timing)
