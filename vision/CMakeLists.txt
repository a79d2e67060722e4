# ftsim::vision — camera models and the JPL stereo pipeline. Knows nothing of
# processes, sockets or faults.
ftsim_library(vision
  SOURCES
    src/camera_model.cpp
    src/camera_model_io.cpp
    src/camera_model_check.cpp
    src/rectify.cpp
    src/simd_level.cpp
    src/stereo_params.cpp
    src/prefilter.cpp
    src/correlator.cpp
    src/correlator_simd.cpp
    src/blob_filter.cpp
    src/stereo_geometry.cpp
    src/stereo_pipeline.cpp
    src/disparity_io.cpp
  PUBLIC_DEPS ftsim::base Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
