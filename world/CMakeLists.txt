# ftsim::world — the simulated Mars yard: terrain with Golombek rock fields,
# stereo rendering through the JPL camera models, a rover that slips, and the
# ground truth experiments are scored against. Knows nothing of processes,
# sockets or faults.
ftsim_library(world
  SOURCES
    src/camera_rig.cpp
    src/image_io.cpp
    src/map.cpp
    src/render.cpp
    src/rover.cpp
    src/scenario.cpp
    src/scene.cpp
    src/terrain.cpp
    src/text_io.cpp
  PUBLIC_DEPS ftsim::base ftsim::vision Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
