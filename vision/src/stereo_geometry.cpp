// Stereo geometry on a rectified pair (common A, H, V; seed §2 steps 4 and
// 7): the disparity–depth factor, depth range → disparity range, and
// triangulation of fixed-point disparities to XYZ.
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/vision/stereo_stages.h"

namespace ftsim::vision {

double disparityDepthFactor(const StereoModels& r) {
  FTSIM_CHECK(r.left.a == r.right.a && r.left.h == r.right.h && r.left.v == r.right.v,
              "disparityDepthFactor needs a rectified pair");
  // x_L − x_R = (C_R − C_L)·H / z for any point at depth z = (P − C)·A,
  // because the baseline is perpendicular to A.
  return (r.right.c - r.left.c).dot(r.left.h);
}

DisparityRange disparityRangeForDepth(const StereoModels& rectified, double near, double far) {
  if (!(near > 0 && far > near))
    throw InputError("depth range [" + std::to_string(near) + ", " + std::to_string(far) +
                     "] m: expected 0 < near < far");
  const double f = disparityDepthFactor(rectified);
  if (!(f > 0))
    throw InputError(
        "stereo models: the right camera is not to the right of the left one (focal x baseline " +
        std::to_string(f) + " px m): expected a positive disparity");
  const double hi = std::ceil(f / near), lo = std::floor(f / far);
  if (hi > kMaxDisparity)
    throw InputError("depth range from " + std::to_string(near) + " m needs disparities up to " +
                     std::to_string(hi) + " px: expected at most " + std::to_string(kMaxDisparity));
  DisparityRange out;
  out.min_disparity = std::max(0, static_cast<int>(lo));
  out.num_disparities = static_cast<int>(hi) - out.min_disparity + 1;
  return out;
}

Triangulation triangulate(const cv::Mat& disparity, const StereoModels& rect) {
  FTSIM_CHECK(disparity.type() == CV_16SC1, "triangulate needs a CV_16S disparity");
  const double f = disparityDepthFactor(rect);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Triangulation t;
  t.xyz = cv::Mat(disparity.size(), CV_32FC3, cv::Scalar(nan, nan, nan));
  t.range = cv::Mat(disparity.size(), CV_32FC1, cv::Scalar(nan));
  t.mask = cv::Mat(disparity.size(), CV_8UC1, cv::Scalar(0));
  const Vec3& a = rect.left.a;
  const Vec3& c = rect.left.c;
  for (int y = 0; y < disparity.rows; ++y) {
    const std::int16_t* d = disparity.ptr<std::int16_t>(y);
    auto* xyz = t.xyz.ptr<cv::Vec3f>(y);
    float* range = t.range.ptr<float>(y);
    std::uint8_t* mask = t.mask.ptr<std::uint8_t>(y);
    const Vec3 vy = rect.left.v - y * a;
    for (int x = 0; x < disparity.cols; ++x) {
      if (d[x] == kInvalidDisparity || d[x] <= 0) continue;
      // The ray through (x, y) is perpendicular to H − xA and V − yA;
      // scaled to unit depth along A, the point is C + z·u.
      const Vec3 dir = vy.cross(rect.left.h - x * a);
      const double along = dir.dot(a);
      if (std::abs(along) < 1e-12) continue;
      const double z = f * kDisparityScale / d[x];
      const Vec3 p = c + (z / along) * dir;
      xyz[x] = cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                         static_cast<float>(p.z()));
      range[x] = static_cast<float>((p - c).norm());
      mask[x] = 255;
      t.points.emplace_back(xyz[x][0], xyz[x][1], xyz[x][2]);
    }
  }
  return t;
}

}  // namespace ftsim::vision
