ftsim_test(test_experiments_throughput SOURCES test_throughput.cpp DEPS ftsim::experiments ftsim::app)
add_dependencies(test_experiments_throughput ftsim-coproc)
target_include_directories(test_experiments_throughput PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
