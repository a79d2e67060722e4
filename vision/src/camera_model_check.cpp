#include "ftsim/vision/camera_model_check.h"

#include <algorithm>
#include <cmath>

namespace ftsim::vision {

RoundTripStats roundTrip(const CameraModel& m, double step, double range) {
  RoundTripStats s;
  double sum = 0;
  auto axis = [step](int size) {
    std::vector<double> v;
    for (double x = 0; x < size - 1; x += step) v.push_back(x);
    v.push_back(size - 1);  // always include the far edge
    return v;
  };
  const auto xs = axis(m.width), ys = axis(m.height);
  for (const double y : ys) {
    for (const double x : xs) {
      ++s.pixels;
      const Ray ray = unproject(m, Vec2(x, y));
      const Projection p =
          ray.ok() ? project(m, ray.origin + range * ray.direction) : Projection{ray.status};
      if (!p.ok()) {
        ++s.failed;
        continue;
      }
      const double err = (p.pixel - Vec2(x, y)).norm();
      sum += err;
      if (err > s.max_error) {
        s.max_error = err;
        s.worst_pixel = Vec2(x, y);
      }
    }
  }
  const long ok = s.pixels - s.failed;
  s.mean_error = ok > 0 ? sum / ok : 0;
  return s;
}

Mat23 numericJacobian(const CameraModel& m, const Vec3& point, double h) {
  Mat23 j;
  for (int k = 0; k < 3; ++k) {
    Vec3 dp = Vec3::Zero();
    dp[k] = h;
    const Projection a = project(m, point + dp), b = project(m, point - dp);
    j.col(k) = (a.pixel - b.pixel) / (2 * h);
  }
  return j;
}

JacobianStats jacobianCheck(const CameraModel& m, int n, double range) {
  JacobianStats s;
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      const Vec2 px((m.width - 1) * (0.05 + 0.9 * ix / (n - 1.0)),
                    (m.height - 1) * (0.05 + 0.9 * iy / (n - 1.0)));
      const Ray ray = unproject(m, px);
      if (!ray.ok()) continue;
      const Vec3 p = ray.origin + range * ray.direction;
      const Projection pr = project(m, p, true);
      if (!pr.ok()) continue;
      const Mat23 num = numericJacobian(m, p);
      ++s.points;
      s.max_rel_error = std::max(s.max_rel_error, (pr.jacobian - num).norm() / num.norm());
    }
  }
  return s;
}

}  // namespace ftsim::vision
