ftsim_test(test_timing SOURCES test_event_queue.cpp test_calibration.cpp DEPS ftsim::timing)
