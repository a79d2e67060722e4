# ftsim::world — the simulated Mars yard: terrain with Golombek rock fields,
# stereo rendering through the JPL camera models, a rover that slips, and the
# ground truth experiments are scored against. Knows nothing of processes,
# sockets or faults.
ftsim_library(world
  SOURCES
    src/camera_rig.cpp
    src/image_io.cpp
    src/map.cpp
    src/random.cpp
    src/render.cpp
    src/rover.cpp
    src/scenario.cpp
    src/scene.cpp
    src/terrain.cpp
    src/terrain_march.cpp
    src/text_io.cpp
  PUBLIC_DEPS ftsim::base ftsim::vision Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
# The vector march agrees with the scalar one bit for bit only without fused
# multiply-adds. GCC 12's AVX-512 headers start many intrinsics from
# _mm512_undefined_*(), which -W(maybe-)uninitialized reports falsely.
set_source_files_properties(src/terrain_march.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-Wno-maybe-uninitialized;-Wno-uninitialized")
