# ftsim::timing — modelled time: the Tick, the discrete-event queue, processor
# and bus models that turn work counts into modelled seconds, and the Table 2/3
# calibration fit. No sockets, no processes, nothing of the simulated world.
ftsim_library(timing
  SOURCES
    src/event_queue.cpp
    src/processor_model.cpp
    src/calibration.cpp
  PUBLIC_DEPS ftsim::base)
