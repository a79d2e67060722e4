ftsim_test(test_coproc_protocol SOURCES test_protocol.cpp DEPS ftsim::coproc)
ftsim_test(test_coproc_worker SOURCES test_worker_tcp.cpp DEPS ftsim::coproc)
add_dependencies(test_coproc_worker ftsim-coproc)
ftsim_test(test_coproc_jobs SOURCES test_nav_jobs.cpp DEPS ftsim::coproc)
