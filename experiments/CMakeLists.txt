# ftsim::experiments — what users run on the master: throughput-vs-redundancy
# runs over architectures, the Table 2/3 reference scene, and traverses with
# faults judged against their golden runs. Puts the flight software (rh_proc) into the simulated world.
ftsim_library(experiments
  SOURCES
    src/throughput.cpp
    src/calibration_scene.cpp
    src/simulated_rover.cpp
    src/fault_run.cpp
    src/replay.cpp
  PUBLIC_DEPS ftsim::rh_proc ftsim::timing ftsim::world ftsim::fault_injection
  PRIVATE_DEPS spdlog::spdlog)
