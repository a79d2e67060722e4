# ftsim::coproc — what master and co-processor workers share: the wire
# protocol (socket-free framing, codec, CRC-32C), job definitions and their
# executors, and the worker executable ftsim-coproc.
ftsim_library(coproc
  SOURCES
    src/crc32c.cpp
    src/frame.cpp
  PUBLIC_DEPS ftsim::base)
