ftsim_test(test_rh_proc_time SOURCES test_mission.cpp DEPS ftsim::rh_proc)
ftsim_test(test_rh_proc_workers SOURCES test_worker_pool.cpp test_redundancy.cpp DEPS ftsim::rh_proc)
add_dependencies(test_rh_proc_workers ftsim-coproc)
target_include_directories(test_rh_proc_workers PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
