#include "ftsim/vision/camera_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace ftsim::vision {
namespace {

constexpr int kMaxNewtonIterations = 100;
// Below this angle from the optical axis [rad] the distortion terms reduce to
// their on-axis limits; the general formulas would divide 0 by 0.
constexpr double kSmallAngle = 1e-9;
constexpr double kLinearityEpsilon = 1e-15;

struct PixelRow {
  double x, y, alpha;
};

// The linear CAHV projection of a vector p = P − C.
PixelRow cahvProject(const CameraModel& m, const Vec3& p) {
  const double alpha = p.dot(m.a);
  return {p.dot(m.h) / alpha, p.dot(m.v) / alpha, alpha};
}

// d pixel / d p for the linear CAHV projection of p.
Mat23 cahvJacobian(const CameraModel& m, const PixelRow& px) {
  Mat23 j;
  j.row(0) = (m.h - px.x * m.a).transpose() / px.alpha;
  j.row(1) = (m.v - px.y * m.a).transpose() / px.alpha;
  return j;
}

// The unit ray of the linear CAHV model through (x, y), on the side of A.
Vec3 cahvRay(const CameraModel& m, const Vec2& px) {
  Vec3 d = (m.v - px.y() * m.a).cross(m.h - px.x() * m.a);
  if (d.dot(m.a) < 0) d = -d;
  return d.normalized();
}

// E(θ) = e0 + e1·θ² + e2·θ⁴ and its derivative.
double entrance(const Vec3& e, double th) {
  const double t2 = th * th;
  return e[0] + e[1] * t2 + e[2] * t2 * t2;
}
double entranceDeriv(const Vec3& e, double th) { return 2 * e[1] * th + 4 * e[2] * th * th * th; }

// χ(θ) for linearity L and dχ/dθ.
double chiOf(double lin, double th) {
  if (lin > kLinearityEpsilon) return std::tan(lin * th) / lin;
  if (lin < -kLinearityEpsilon) return std::sin(lin * th) / lin;
  return th;
}
double chiDeriv(double lin, double th) {
  if (lin > kLinearityEpsilon) {
    const double c = std::cos(lin * th);
    return 1.0 / (c * c);
  }
  if (lin < -kLinearityEpsilon) return std::cos(lin * th);
  return 1.0;
}

// Solves (1+r0)·u + r1·u³ + r2·u⁵ = target for u >= 0 (the radial
// distortion of CAHVOR/CAHVORE inverted). Returns false if the polynomial is
// not monotonic there (beyond the valid field) or Newton does not converge.
bool invertRadial(const Vec3& r, double target, double* u_out) {
  double u = target;
  for (int i = 0; i < kMaxNewtonIterations; ++i) {
    const double u2 = u * u;
    const double f = (1 + r[0]) * u + r[1] * u2 * u + r[2] * u2 * u2 * u - target;
    const double df = (1 + r[0]) + 3 * r[1] * u2 + 5 * r[2] * u2 * u2;
    if (!(df > 0)) return false;
    const double du = f / df;
    u -= du;
    if (std::abs(du) <= 1e-15 * (1 + std::abs(u))) {
      *u_out = u;
      return u >= 0;
    }
  }
  return false;
}

Projection projectCahv(const CameraModel& m, const Vec3& p, bool with_jacobian) {
  Projection out;
  const PixelRow px = cahvProject(m, p);
  if (!(px.alpha > 0)) {
    out.status = ProjectStatus::kBehindCamera;
    return out;
  }
  out.pixel = {px.x, px.y};
  if (with_jacobian) out.jacobian = cahvJacobian(m, px);
  return out;
}

Projection projectCahvor(const CameraModel& m, const Vec3& p, bool with_jacobian) {
  Projection out;
  const Vec3 o = m.o.normalized();
  const double omega = p.dot(o);
  if (!(omega > 0)) {
    out.status = ProjectStatus::kBehindCamera;
    return out;
  }
  const Vec3 lambda = p - omega * o;
  const double tau = lambda.squaredNorm() / (omega * omega);
  const Vec3& r = m.r;
  // The distortion u ↦ u(1 + μ(u²)) must be increasing, else the image folds.
  if (!(1 + r[0] + 3 * r[1] * tau + 5 * r[2] * tau * tau > 0)) {
    out.status = ProjectStatus::kOutsideValidField;
    return out;
  }
  const double mu = r[0] + (r[1] + r[2] * tau) * tau;
  const Vec3 pp = p + mu * lambda;
  const PixelRow px = cahvProject(m, pp);
  if (!(px.alpha > 0)) {
    out.status = ProjectStatus::kBehindCamera;
    return out;
  }
  out.pixel = {px.x, px.y};
  if (with_jacobian) {
    const Mat3 perp = Mat3::Identity() - o * o.transpose();
    const Eigen::RowVector3d dtau =
        2 * lambda.transpose() / (omega * omega) - 2 * tau / omega * o.transpose();
    const double dmu_dtau = r[1] + 2 * r[2] * tau;
    const Mat3 dpp = Mat3::Identity() + mu * perp + lambda * (dmu_dtau * dtau);
    out.jacobian = cahvJacobian(m, px) * dpp;
  }
  return out;
}

Projection projectCahvore(const CameraModel& m, const Vec3& p, bool with_jacobian) {
  Projection out;
  const Vec3 o = m.o.normalized();
  const Vec3& r = m.r;
  const Vec3& e = m.e;
  const double lin = m.linearity;
  const double zeta = p.dot(o);
  const Vec3 lambda = p - zeta * o;
  const double l = lambda.norm();

  // θ: the angle of the incoming ray from O, accounting for the entrance pupil
  // moving along O; Newton from the pinhole angle.
  double th = std::atan2(l, zeta);
  bool converged = false;
  double dfdth = 0;
  for (int i = 0; i < kMaxNewtonIterations; ++i) {
    const double s = std::sin(th), c = std::cos(th);
    const double f = zeta * s - l * c - (th - s) * entrance(e, th);
    dfdth = zeta * c + l * s - (1 - c) * entrance(e, th) - (th - s) * entranceDeriv(e, th);
    if (dfdth == 0) break;
    const double dth = f / dfdth;
    th -= dth;
    if (std::abs(dth) <= 1e-15 * (1 + std::abs(th))) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    out.status = ProjectStatus::kNoConvergence;
    return out;
  }
  // Models here describe lenses with less than a 180° field: a ray 90° or
  // more off the optical axis comes from behind the camera.
  if (th >= std::numbers::pi / 2 || zeta <= 0) {
    out.status = ProjectStatus::kBehindCamera;
    return out;
  }
  if (th < 0 || std::abs(lin) * th >= std::numbers::pi / 2) {
    out.status = ProjectStatus::kOutsideValidField;
    return out;
  }

  Vec3 pp;
  Mat3 dpp;
  const Mat3 perp = Mat3::Identity() - o * o.transpose();
  if (th < kSmallAngle) {
    // On the axis: ζ' → ζ and μ → r0.
    pp = zeta * o + (1 + r[0]) * lambda;
    dpp = o * o.transpose() + (1 + r[0]) * perp;
  } else {
    const double chi = chiOf(lin, th);
    const double chi2 = chi * chi;
    const double zetap = l / chi;
    const double mu = r[0] + r[1] * chi2 + r[2] * chi2 * chi2;
    const double dmu_dchi = 2 * r[1] * chi + 4 * r[2] * chi2 * chi;
    // The radial map χ ↦ (1+μ(χ))·χ must be increasing, else the image folds.
    if (!((1 + r[0]) + 3 * r[1] * chi2 + 5 * r[2] * chi2 * chi2 > 0)) {
      out.status = ProjectStatus::kOutsideValidField;
      return out;
    }
    pp = zetap * o + (1 + mu) * lambda;
    if (with_jacobian) {
      const Vec3 lhat = lambda / l;
      // Implicit function theorem on f(θ; ζ, l) = 0.
      const Eigen::RowVector3d dth =
          -(std::sin(th) * o.transpose() - std::cos(th) * lhat.transpose()) / dfdth;
      const Eigen::RowVector3d dchi = chiDeriv(lin, th) * dth;
      const Eigen::RowVector3d dzetap = lhat.transpose() / chi - (l / chi2) * dchi;
      dpp = o * dzetap + lambda * (dmu_dchi * dchi) + (1 + mu) * perp;
    }
  }
  const PixelRow px = cahvProject(m, pp);
  if (!(px.alpha > 0)) {
    out.status = ProjectStatus::kBehindCamera;
    return out;
  }
  out.pixel = {px.x, px.y};
  if (with_jacobian) out.jacobian = cahvJacobian(m, px) * dpp;
  return out;
}

Ray unprojectCahvor(const CameraModel& m, const Vec2& pixel) {
  Ray out;
  out.origin = m.c;
  const Vec3 o = m.o.normalized();
  const Vec3 d = cahvRay(m, pixel);
  const double omega = d.dot(o);
  if (!(omega > 0)) {
    out.status = ProjectStatus::kOutsideValidField;
    return out;
  }
  const Vec3 lambda = d - omega * o;
  const double lmag = lambda.norm();
  if (lmag < kSmallAngle * omega) {
    // On the axis the radial terms only scale λ, which is zero here.
    out.direction = d;
    return out;
  }
  double u = 0;
  if (!invertRadial(m.r, lmag / omega, &u)) {
    out.status = ProjectStatus::kOutsideValidField;
    return out;
  }
  out.direction = (o + u * lambda / lmag).normalized();
  return out;
}

Ray unprojectCahvore(const CameraModel& m, const Vec2& pixel) {
  Ray out;
  out.origin = m.c;
  const Vec3 o = m.o.normalized();
  const double lin = m.linearity;
  const Vec3 d = cahvRay(m, pixel);
  const double zetap = d.dot(o);
  if (!(zetap > 0)) {
    out.status = ProjectStatus::kOutsideValidField;
    return out;
  }
  const Vec3 lambdap = d - zetap * o;
  const double lp = lambdap.norm();
  if (lp < kSmallAngle * zetap) {
    out.direction = d;
    return out;
  }
  double chi = 0;
  if (!invertRadial(m.r, lp / zetap, &chi)) {
    out.status = ProjectStatus::kOutsideValidField;
    return out;
  }
  double th;
  if (lin > kLinearityEpsilon) {
    th = std::atan(lin * chi) / lin;
  } else if (lin < -kLinearityEpsilon) {
    if (std::abs(lin * chi) > 1) {
      out.status = ProjectStatus::kOutsideValidField;
      return out;
    }
    th = std::asin(lin * chi) / lin;
  } else {
    th = chi;
  }
  if (th >= std::numbers::pi / 2) {
    out.status = ProjectStatus::kOutsideValidField;
    return out;
  }
  const double s = std::sin(th);
  out.direction = (std::cos(th) * o + s * lambdap / lp).normalized();
  // The entrance pupil sits ahead of C by δ along O, growing with θ.
  if (th >= kSmallAngle) out.origin = m.c + ((th - s) / s) * entrance(m.e, th) * o;
  return out;
}

}  // namespace

std::string_view toString(CameraModelType t) {
  switch (t) {
    case CameraModelType::kCahv:
      return "CAHV";
    case CameraModelType::kCahvor:
      return "CAHVOR";
    case CameraModelType::kCahvore:
      return "CAHVORE";
  }
  return "?";
}

std::string_view toString(ProjectStatus s) {
  switch (s) {
    case ProjectStatus::kOk:
      return "ok";
    case ProjectStatus::kBehindCamera:
      return "behind camera";
    case ProjectStatus::kOutsideValidField:
      return "outside valid field";
    case ProjectStatus::kNoConvergence:
      return "no convergence";
  }
  return "?";
}

Projection project(const CameraModel& m, const Vec3& point, bool with_jacobian) {
  const Vec3 p = point - m.c;
  switch (m.type) {
    case CameraModelType::kCahv:
      return projectCahv(m, p, with_jacobian);
    case CameraModelType::kCahvor:
      return projectCahvor(m, p, with_jacobian);
    case CameraModelType::kCahvore:
      return projectCahvore(m, p, with_jacobian);
  }
  return {};
}

Ray unproject(const CameraModel& m, const Vec2& pixel) {
  switch (m.type) {
    case CameraModelType::kCahv:
      return {ProjectStatus::kOk, m.c, cahvRay(m, pixel)};
    case CameraModelType::kCahvor:
      return unprojectCahvor(m, pixel);
    case CameraModelType::kCahvore:
      return unprojectCahvore(m, pixel);
  }
  return {};
}

CahvInternals internals(const CameraModel& m) {
  CahvInternals in;
  in.hc = m.a.dot(m.h);
  in.vc = m.a.dot(m.v);
  in.hs = m.a.cross(m.h).norm();
  in.vs = m.a.cross(m.v).norm();
  const Vec3 hp = (m.h - in.hc * m.a) / in.hs;
  const Vec3 vp = (m.v - in.vc * m.a) / in.vs;
  in.theta = std::acos(std::clamp(hp.dot(vp), -1.0, 1.0));
  return in;
}

FieldOfView fieldOfView(const CameraModel& m) {
  const double x0 = -0.5, x1 = m.width - 0.5, y0 = -0.5, y1 = m.height - 0.5;
  const double xc = (m.width - 1) / 2.0, yc = (m.height - 1) / 2.0;
  auto angle = [&](Vec2 p, Vec2 q) {
    const Ray a = unproject(m, p), b = unproject(m, q);
    if (!a.ok() || !b.ok()) return std::nan("");
    return std::acos(std::clamp(a.direction.dot(b.direction), -1.0, 1.0));
  };
  return {angle({x0, yc}, {x1, yc}), angle({xc, y0}, {xc, y1}), angle({x0, y0}, {x1, y1})};
}

CameraModel transformed(const CameraModel& m, const Mat3& rotation, const Vec3& translation) {
  CameraModel out = m;
  out.c = rotation * m.c + translation;
  out.a = rotation * m.a;
  out.h = rotation * m.h;
  out.v = rotation * m.v;
  out.o = rotation * m.o;
  return out;
}

CameraModel scaled(const CameraModel& m, double scale, double offset) {
  CameraModel out = m;
  out.h = scale * (m.h + offset * m.a);
  out.v = scale * (m.v + offset * m.a);
  out.width = static_cast<int>(std::floor(m.width * scale));
  out.height = static_cast<int>(std::floor(m.height * scale));
  return out;
}

CameraModel halved(const CameraModel& m) { return scaled(m, 0.5, -0.5); }

CameraModel makeCahv(int width, int height, double focal, const Mat3& axes, const Vec3& c) {
  CameraModel m;
  m.type = CameraModelType::kCahv;
  m.width = width;
  m.height = height;
  m.c = c;
  m.a = axes.col(2).normalized();
  m.o = m.a;
  m.h = focal * axes.col(0).normalized() + (width - 1) / 2.0 * m.a;
  m.v = focal * axes.col(1).normalized() + (height - 1) / 2.0 * m.a;
  return m;
}

double focalForFieldOfView(int width, double hfov, double linearity) {
  return (width / 2.0) / chiOf(linearity, hfov / 2);
}

bool CameraModel::operator==(const CameraModel& o2) const {
  if (type != o2.type || width != o2.width || height != o2.height || c != o2.c || a != o2.a ||
      h != o2.h || v != o2.v)
    return false;
  if (type == CameraModelType::kCahv) return true;
  if (o != o2.o || r != o2.r) return false;
  return type == CameraModelType::kCahvor || (e == o2.e && linearity == o2.linearity);
}

std::string checkModel(const CameraModel& m) {
  auto finite = [](const Vec3& x) { return x.allFinite(); };
  if (m.width <= 0 || m.height <= 0) return "image size must be positive";
  if (!finite(m.c) || !finite(m.a) || !finite(m.h) || !finite(m.v) || !finite(m.o) ||
      !finite(m.r) || !finite(m.e) || !std::isfinite(m.linearity))
    return "all model numbers must be finite";
  if (std::abs(m.a.norm() - 1) > 1e-2) return "A must be a unit vector";
  if (m.a.cross(m.h).norm() < 1e-9) return "H must not be parallel to A";
  if (m.a.cross(m.v).norm() < 1e-9) return "V must not be parallel to A";
  if (m.type != CameraModelType::kCahv && std::abs(m.o.norm() - 1) > 1e-2)
    return "O must be a unit vector";
  if (m.type == CameraModelType::kCahvore && (m.linearity < -1 || m.linearity > 2))
    return "linearity must be in [-1, 2]";
  return {};
}

}  // namespace ftsim::vision
