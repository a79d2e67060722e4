# ftsim::rh_proc — the rad-hard master's flight software: the navigation
# cycle, redundancy policies, dispatch to the co-processor worker pool and the
# master's state. Runs on the mission clock (ftsim::timing).
ftsim_library(rh_proc
  SOURCES
    src/worker_pool.cpp
    src/redundancy.cpp
    src/mission.cpp
    src/master_state.cpp
    src/traverse.cpp
  PUBLIC_DEPS ftsim::base ftsim::timing ftsim::vision ftsim::nav ftsim::coproc ftsim::voter
  PRIVATE_DEPS spdlog::spdlog)
