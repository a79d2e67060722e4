# ftsim::app — the `ftsim` command line: one file per command group, the
# whole-program configuration (Config) and the output formats (CSV, JSON
# Lines, Markdown, pictures). Everything else is a library below it.
ftsim_library(app
  SOURCES
    src/config.cpp
    src/traverse_output.cpp
    src/cli.cpp
    src/cmd_calibrate.cpp
    src/cmd_camera.cpp
    src/cmd_config.cpp
    src/cmd_stereo.cpp
    src/cmd_throughput.cpp
    src/cmd_inject.cpp
    src/cmd_campaign.cpp
    src/cmd_report.cpp
    src/report_document.cpp
    src/report_script.cpp
    src/cmd_traverse.cpp
    src/cmd_world.cpp
  PUBLIC_DEPS ftsim::campaign ftsim::experiments ftsim::rh_proc ftsim::timing ftsim::base Boost::program_options
  PRIVATE_DEPS spdlog::spdlog opencv_imgcodecs opencv_imgproc)

# The report scripts (matplotlib) live in reports/ of the source tree.
target_compile_definitions(ftsim_app PRIVATE FTSIM_REPORTS_DIR="${PROJECT_SOURCE_DIR}/reports")

add_executable(ftsim src/main.cpp)
target_link_libraries(ftsim PRIVATE ftsim::app)
ftsim_target_defaults(ftsim)
