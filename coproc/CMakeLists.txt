# ftsim::coproc — what master and co-processor workers share: the wire
# protocol (socket-free framing, codec, CRC-32C), the Asio channel, job
# definitions and their executors, and the worker executable ftsim-coproc.
ftsim_library(coproc
  SOURCES
    src/crc32c.cpp
    src/frame.cpp
    src/jobs.cpp
    src/job_kinds.cpp
    src/nav_jobs.cpp
    src/persistent_state.cpp
    src/worker.cpp
    src/worker_cli.cpp
    src/fork_server.cpp
  PUBLIC_DEPS ftsim::base ftsim::timing ftsim::vision ftsim::nav ftsim::voter Boost::headers Threads::Threads
  PRIVATE_DEPS spdlog::spdlog Boost::program_options)

add_executable(ftsim-coproc src/worker_main.cpp)
target_link_libraries(ftsim-coproc PRIVATE ftsim::coproc)
ftsim_target_defaults(ftsim-coproc)
