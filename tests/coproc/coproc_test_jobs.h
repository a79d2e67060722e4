// Test support: a small stereo job and a small GESTALT job, deterministic.
#pragma once

#include <random>

#include "ftsim/coproc/nav_jobs.h"

namespace ftsim::test {

using coproc::GestaltJob;
using coproc::StereoJob;

/// A random-texture pair with the right image shifted by 8 px, and a CAHV
/// pair 20 cm apart looking along rover +x; with `rectify` the right focal
/// length differs by 1 px, so the pipeline builds and keeps remap tables.
inline StereoJob stereoJob(bool rectify = false) {
  StereoJob j;
  std::mt19937 rng(3);
  cv::Mat base(96, 160, CV_8UC1);
  for (int y = 0; y < base.rows; ++y)
    for (int x = 0; x < base.cols; ++x)
      base.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(rng() & 0xff);
  j.left = base.clone();
  j.right = cv::Mat(base.size(), CV_8UC1, cv::Scalar(0));
  base.colRange(8, base.cols).copyTo(j.right.colRange(0, base.cols - 8));
  vision::Mat3 axes;
  axes << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera x right = rover −y, y down = −z, z forward = +x
  vision::StereoModels m;
  m.left = vision::makeCahv(160, 96, 120, axes, {0, 0.1, 1});
  m.right = vision::makeCahv(160, 96, rectify ? 121 : 120, axes, {0, -0.1, 1});
  j.models = m;
  j.params.ndisp = 16;
  j.params.window = 5;
  j.params.blob_min_pixels = 10;
  return j;
}

/// A GESTALT step over a gently tilted ground plane ahead of the rover.
inline GestaltJob gestaltJob() {
  GestaltJob j;
  j.estimate = {1.0, 2.0, 0, 0, 0, 0.3};
  j.map = nav::initMap(j.params, j.estimate);
  j.goal = {6.0, 4.0};
  for (int i = 0; i < 60; ++i)
    for (int k = 0; k < 40; ++k) {
      const float x = 0.5f + 0.05f * i, y = -1.0f + 0.05f * k;
      j.points.emplace_back(x, y, 0.02f * x);
    }
  return j;
}

}  // namespace ftsim::test
