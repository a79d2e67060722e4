# ftsim::rh_proc — the modelled rad-hard master: configuration, the CLI and
# (in later issues) dispatch, redundancy policies and the traverse loop.
ftsim_library(rh_proc
  SOURCES
    src/config.cpp
    src/event_queue.cpp
    src/worker_pool.cpp
    src/redundancy.cpp
    src/processor_model.cpp
    src/calibration.cpp
    src/job_timing.cpp
    src/param_yaml.cpp
    src/cli.cpp
    src/cmd_camera.cpp
    src/cmd_config.cpp
  PUBLIC_DEPS ftsim::base ftsim::vision ftsim::coproc ftsim::voter yaml-cpp Boost::program_options
  PRIVATE_DEPS spdlog::spdlog)

add_executable(ftsim src/main.cpp)
target_link_libraries(ftsim PRIVATE ftsim::rh_proc)
ftsim_target_defaults(ftsim)
