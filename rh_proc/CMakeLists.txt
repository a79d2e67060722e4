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
    src/calibration_scene.cpp
    src/job_timing.cpp
    src/traverse.cpp
    src/traverse_output.cpp
    src/cmd_traverse.cpp
    src/cmd_calibrate.cpp
    src/throughput.cpp
    src/cmd_throughput.cpp
    src/param_yaml.cpp
    src/cli.cpp
    src/cmd_camera.cpp
    src/cmd_config.cpp
    src/cmd_stereo.cpp
    src/cmd_world.cpp
  PUBLIC_DEPS ftsim::base ftsim::vision ftsim::world ftsim::nav ftsim::coproc ftsim::voter yaml-cpp Boost::program_options
  PRIVATE_DEPS spdlog::spdlog opencv_imgcodecs opencv_imgproc)

# The report scripts (matplotlib) live in reports/ of the source tree.
target_compile_definitions(ftsim_rh_proc PRIVATE FTSIM_REPORTS_DIR="${PROJECT_SOURCE_DIR}/reports")

add_executable(ftsim src/main.cpp)
target_link_libraries(ftsim PRIVATE ftsim::rh_proc)
ftsim_target_defaults(ftsim)
