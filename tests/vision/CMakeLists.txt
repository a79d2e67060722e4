ftsim_test(test_vision_camera
  SOURCES
    test_camera_model.cpp
    test_camera_model_io.cpp
    test_rectify.cpp
  DEPS ftsim::vision opencv_imgproc)
