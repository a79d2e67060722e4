ftsim_test(test_experiments_throughput SOURCES test_throughput.cpp DEPS ftsim::experiments ftsim::app)
add_dependencies(test_experiments_throughput ftsim-coproc)
target_include_directories(test_experiments_throughput PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
ftsim_test(test_experiments_traverse SOURCES test_traverse.cpp DEPS ftsim::experiments ftsim::app)
ftsim_test(test_experiments_host_load SOURCES test_host_load.cpp DEPS ftsim::experiments ftsim::app)
add_dependencies(test_experiments_host_load ftsim-coproc)
# Fast-forward against full runs; the sanitized build runs the cases marked
# `sanitize` (a sanitized traverse is ~10x slower).
ftsim_test(test_experiments_replay SOURCES test_replay.cpp DEPS ftsim::experiments ftsim::app)
add_dependencies(test_experiments_replay ftsim-coproc ftsim-coproc-fi)
if(FTSIM_SANITIZE)
  target_compile_definitions(test_experiments_replay PRIVATE FTSIM_REPLAY_SANITIZED_ONLY=1)
endif()
