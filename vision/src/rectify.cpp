#include "ftsim/vision/rectify.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "ftsim/base/check.h"

namespace ftsim::vision {

StereoModels rectifiedModels(const StereoModels& pair, const RectifyOptions& opt) {
  const CameraModel& l = pair.left;
  const CameraModel& r = pair.right;
  const CahvInternals il = internals(l), ir = internals(r);
  const Vec3 hp_l = (l.h - il.hc * l.a) / il.hs;
  const Vec3 vp_l = (l.v - il.vc * l.a) / il.vs;

  // New horizontal axis: the baseline, pointing the way the left camera's H'
  // does (the right camera sits at +x).
  const Vec3 baseline = r.c - l.c;
  FTSIM_CHECK(baseline.norm() > 0, "stereo pair with zero baseline");
  Vec3 hp = baseline.normalized();
  if (hp.dot(hp_l) < 0) hp = -hp;
  // New pointing axis: the mean of both, made perpendicular to the baseline.
  Vec3 a = (l.a.normalized() + r.a.normalized()).normalized();
  a = (a - a.dot(hp) * hp).normalized();
  Vec3 vp = a.cross(hp);
  if (vp.dot(vp_l) < 0) vp = -vp;

  const double f = opt.focal_scale * std::min({il.hs, il.vs, ir.hs, ir.vs});
  const int w = opt.width > 0 ? opt.width : l.width;
  const int h = opt.height > 0 ? opt.height : l.height;
  CameraModel out;
  out.type = CameraModelType::kCahv;
  out.width = w;
  out.height = h;
  out.a = a;
  out.h = f * hp + (w - 1) / 2.0 * a;
  out.v = f * vp + (h - 1) / 2.0 * a;
  StereoModels res{out, out};
  res.left.c = l.c;
  res.right.c = r.c;
  return res;
}

RemapTable rectificationMap(const CameraModel& original, const CameraModel& rectified,
                            double cahvore_range) {
  RemapTable t{cv::Mat(rectified.height, rectified.width, CV_32FC1),
               cv::Mat(rectified.height, rectified.width, CV_32FC1)};
  for (int y = 0; y < rectified.height; ++y) {
    float* mx = t.map_x.ptr<float>(y);
    float* my = t.map_y.ptr<float>(y);
    for (int x = 0; x < rectified.width; ++x) {
      const Ray ray = unproject(rectified, Vec2(x, y));
      const Projection p = project(original, ray.origin + cahvore_range * ray.direction);
      const bool inside = p.ok() && p.pixel.x() > -1 && p.pixel.y() > -1 &&
                          p.pixel.x() < original.width && p.pixel.y() < original.height;
      mx[x] = inside ? static_cast<float>(p.pixel.x()) : -1.f;
      my[x] = inside ? static_cast<float>(p.pixel.y()) : -1.f;
    }
  }
  return t;
}

cv::Mat rectifyImage(const cv::Mat& image, const RemapTable& table) {
  cv::Mat out;
  cv::remap(image, out, table.map_x, table.map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  return out;
}

}  // namespace ftsim::vision
