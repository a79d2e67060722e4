// Stereo rectification: warping a CAHV/CAHVOR/CAHVORE pair to a common linear
// CAHV pair (shared A, H, V; each camera keeps its own C), and the image
// remap that produces the rectified, row-aligned images.
//
// After warping, the horizontal axis of both models is the baseline, so any
// 3D point projects to the same row in both rectified images and disparity is
// a purely horizontal, integer search (seed §2 step 2).
//
// Pure functions; the remap tables are immutable once built and may be shared
// between threads.
#pragma once

#include <opencv2/core.hpp>

#include "ftsim/vision/camera_model.h"

namespace ftsim::vision {

struct RectifyOptions {
  int width = 0;             ///< rectified image width [px]; 0 = the left input's
  int height = 0;            ///< rectified image height [px]; 0 = the left input's
  double focal_scale = 1.0;  ///< rectified focal length ÷ the smallest input focal length
  /// Distance [m] at which rays are sampled when building the remap of a
  /// CAHVORE camera, whose entrance pupil moves with the ray angle.
  double cahvore_range = 1.0;
};

struct StereoModels {
  CameraModel left;
  CameraModel right;
};

/// The common linear pair for `pair` (the right camera on the +H side of the
/// left one). Both outputs are CAHV with identical A, H and V.
StereoModels rectifiedModels(const StereoModels& pair, const RectifyOptions& opt = {});

/// Per rectified pixel, where to sample the original image: two CV_32FC1
/// maps for cv::remap; −1 where the ray does not image in the original.
struct RemapTable {
  cv::Mat map_x;
  cv::Mat map_y;
};

RemapTable rectificationMap(const CameraModel& original, const CameraModel& rectified,
                            double cahvore_range = 1.0);

/// The original image resampled into the rectified geometry (bilinear; black
/// outside). `image` is 8-bit, one channel.
cv::Mat rectifyImage(const cv::Mat& image, const RemapTable& table);

}  // namespace ftsim::vision
