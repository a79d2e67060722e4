ftsim_test(test_vision_camera
  SOURCES
    test_camera_model.cpp
    test_camera_model_io.cpp
    test_rectify.cpp
  DEPS ftsim::vision opencv_imgproc)

ftsim_test(test_vision_stereo
  SOURCES
    test_stereo_correlator.cpp
    test_stereo_pipeline.cpp
    test_stereo_probes.cpp
  DEPS ftsim::vision opencv_imgproc opencv_imgcodecs)

# The `ftsim stereo` command (ftsim::rh_proc) on real data; runs build/bin/ftsim
# for the log-line check.
ftsim_test(test_vision_stereo_cli
  SOURCES test_stereo_cli.cpp
  DEPS ftsim::app opencv_imgcodecs)
add_dependencies(test_vision_stereo_cli ftsim)
