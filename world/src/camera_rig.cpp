#include "ftsim/world/camera_rig.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "ftsim/base/check.h"

namespace ftsim::world {
namespace {

using vision::CameraModel;
using vision::Mat3;

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr std::array<EnumName<LensModel>, 3> kLensNames{
    {{LensModel::kCahv, "cahv"}, {LensModel::kCahvor, "cahvor"}, {LensModel::kCahvore, "cahvore"}}};

// Camera axes (x right, y down, z forward) as columns in the rover frame.
Mat3 mountAxes(const CameraMountParams& m) {
  const double psi = m.yaw_deg * kDeg, tau = m.tilt_deg * kDeg;
  const Vec3 z(std::cos(psi) * std::cos(tau), std::sin(psi) * std::cos(tau), -std::sin(tau));
  const Vec3 x(std::sin(psi), -std::cos(psi), 0);
  const Vec3 y = z.cross(x);
  Mat3 axes;
  axes.col(0) = x;
  axes.col(1) = y;
  axes.col(2) = z;
  return axes;
}

CameraModel mountModel(const CameraMountParams& m, const Vec3& centre) {
  const bool ore = m.model == LensModel::kCahvore;
  const double focal =
      vision::focalForFieldOfView(m.width, m.hfov_deg * kDeg, ore ? m.linearity : 1.0);
  CameraModel c = vision::makeCahv(m.width, m.height, focal, mountAxes(m), centre);
  if (m.model != LensModel::kCahv) {
    c.type = ore ? vision::CameraModelType::kCahvore : vision::CameraModelType::kCahvor;
    c.o = c.a;
    c.r = Vec3(m.radial[0], m.radial[1], m.radial[2]);
  }
  if (ore) {
    c.e = Vec3(m.entrance[0], m.entrance[1], m.entrance[2]);
    c.linearity = m.linearity;
  }
  return c;
}

}  // namespace

std::span<const EnumName<LensModel>> enumNames(LensModel) { return kLensNames; }

std::string_view toString(LensModel m) {
  for (const auto& n : kLensNames)
    if (n.value == m) return n.name;
  return "?";
}

ParamCheck CameraMountParams::validate() const {
  const bool ore = model == LensModel::kCahvore;
  if (auto e = firstError({
          checkRange("width", width, 8, 8192),
          checkRange("height", height, 8, 8192),
          checkThat(hfov_deg > 1 && hfov_deg < (ore ? 179.0 : 170.0), "hfov-deg", hfov_deg,
                    ore ? "a value in (1, 179)" : "a value in (1, 170) for a perspective model"),
          checkRange("linearity", linearity, -1.0, 2.0),
          checkThat(!ore || std::abs(linearity) * hfov_deg / 2 < 90, "linearity", linearity,
                    "|linearity| * hfov-deg/2 < 90 deg"),
          checkRange("x", x, -10.0, 10.0),
          checkRange("y", y, -10.0, 10.0),
          checkRange("z", z, 0.01, 10.0),
          checkRange("yaw-deg", yaw_deg, -360.0, 360.0),
          checkRange("tilt-deg", tilt_deg, -89.0, 89.0),
          checkRange("baseline", baseline, 0.001, 5.0),
      }))
    return e;
  for (double r : radial)
    if (!std::isfinite(r) || std::abs(r) > 10)
      return ParamError{"radial", paramText(r), "|r| <= 10"};
  for (double e : entrance)
    if (!std::isfinite(e) || std::abs(e) > 1)
      return ParamError{"entrance", paramText(e), "|e| <= 1"};
  // Every image corner and edge midpoint must have a ray.
  const CameraModel m = mountModel(*this, Vec3::Zero());
  if (const std::string why = vision::checkModel(m); !why.empty())
    return ParamError{"model", std::string(toString(model)), "a valid camera model: " + why};
  for (double fx : {0.0, 0.5, 1.0})
    for (double fy : {0.0, 0.5, 1.0}) {
      const vision::Ray r = vision::unproject(m, Vec2(fx * (width - 1), fy * (height - 1)));
      if (!r.ok())
        return ParamError{"radial", paramText(radial[1]),
                          "distortion and field of view whose whole image has rays (pixel " +
                              paramText(fx * (width - 1)) + ", " + paramText(fy * (height - 1)) +
                              ": " + std::string(vision::toString(r.status)) + ")"};
    }
  return std::nullopt;
}

CameraMountParams frontHazardMount() {
  CameraMountParams m;
  m.model = LensModel::kCahvore;
  m.width = m.height = 512;
  m.hfov_deg = 120;
  m.linearity = 0.6;
  m.radial = {0, -0.02, 0.001};
  m.entrance = {0.004, 0.002, 0};
  m.x = 0.55;
  m.z = 0.50;
  m.tilt_deg = 45;
  m.baseline = 0.10;
  return m;
}

CameraMountParams frontNavMount() {
  CameraMountParams m;
  m.model = LensModel::kCahvor;
  m.width = m.height = 512;
  m.hfov_deg = 45;
  m.linearity = 1.0;
  m.radial = {0, -0.05, 0};
  m.x = 0.30;
  m.z = 1.30;
  m.tilt_deg = 30;
  m.baseline = 0.20;
  return m;
}

CameraMountParams rearHazardMount() {
  CameraMountParams m = frontHazardMount();
  m.x = -0.55;
  m.yaw_deg = 180;
  return m;
}

CameraMountParams bodyMount() {
  CameraMountParams m;
  m.model = LensModel::kCahvor;
  m.width = m.height = 256;
  m.hfov_deg = 103;
  m.linearity = 1.0;
  m.radial = {0, -0.04, 0.004};
  m.x = 0.55;
  m.z = 0.30;
  m.tilt_deg = 45;
  m.baseline = 0.10;
  return m;
}

ParamCheck CameraRigsParams::validate() const {
  if (auto e = front_haz.validate()) return e->within("front-haz");
  if (auto e = front_nav.validate()) return e->within("front-nav");
  if (auto e = rear_haz.validate()) return e->within("rear-haz");
  if (auto e = body.validate()) return e->within("body");
  return std::nullopt;
}

const CameraMountParams* CameraRigsParams::find(std::string_view name) const {
  std::string n(name);
  std::replace(n.begin(), n.end(), '-', '_');
  if (n == "front_haz") return &front_haz;
  if (n == "front_nav") return &front_nav;
  if (n == "rear_haz") return &rear_haz;
  if (n == "body") return &body;
  return nullptr;
}

std::vector<std::string> CameraRigsParams::names() {
  return {"front_haz", "front_nav", "rear_haz", "body"};
}

vision::StereoModels stereoModels(const CameraMountParams& m) {
  const Mat3 axes = mountAxes(m);
  const Vec3 mid(m.x, m.y, m.z);
  const Vec3 right = axes.col(0);
  return {mountModel(m, mid - 0.5 * m.baseline * right),
          mountModel(m, mid + 0.5 * m.baseline * right)};
}

std::vector<BodyBox> roverBodyBoxes(const RoverParams& r) {
  std::vector<BodyBox> boxes;
  const double hw = r.width / 2 - r.wheel_width;
  const double top = r.clearance + r.body_height;
  if (r.body_height > 0)
    boxes.push_back({Vec3(-r.length / 2, -hw, r.clearance), Vec3(r.length / 2, hw, top)});
  if (r.mast_width > 0 && r.mast_height > top)
    boxes.push_back({Vec3(r.mast_x - r.mast_width / 2, -r.mast_width / 2, top),
                     Vec3(r.mast_x + r.mast_width / 2, r.mast_width / 2, r.mast_height)});
  return boxes;
}

double boxEntry(const BodyBox& b, const Vec3& o, const Vec3& d, int* face) {
  double t0 = -kInf, t1 = kInf;
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (d[a] != 0) {
      const double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
      const double near = std::min(ta, tb), far = std::max(ta, tb);
      if (near > t0) {
        t0 = near;
        axis = a;
      }
      t1 = std::min(t1, far);
    } else if (o[a] < b.lo[a] || o[a] > b.hi[a]) {
      return kInf;
    }
  }
  if (t0 > t1 || t0 <= 0 || axis < 0) return kInf;
  // Face: 2·axis, +1 when the outward normal points along +axis.
  if (face) *face = 2 * axis + (d[axis] < 0 ? 1 : 0);
  return t0;
}

CameraRays buildRays(const CameraModel& model, std::span<const BodyBox> body) {
  CameraRays cr;
  cr.model = model;
  const int w = model.width, h = model.height;
  cr.rays.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  std::vector<unsigned char> ok(cr.rays.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t k =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      CameraRays::Ray& r = cr.rays[k];
      const vision::Ray ray = vision::unproject(model, Vec2(x, y));
      r = {0, 0, 0, 0, 0, 1, -1, std::numeric_limits<float>::infinity()};
      if (!ray.ok()) continue;
      ok[k] = 1;
      r.ox = static_cast<float>(ray.origin.x());
      r.oy = static_cast<float>(ray.origin.y());
      r.oz = static_cast<float>(ray.origin.z());
      r.dx = static_cast<float>(ray.direction.x());
      r.dy = static_cast<float>(ray.direction.y());
      r.dz = static_cast<float>(ray.direction.z());
      double t = kInf;
      for (const BodyBox& b : body) t = std::min(t, boxEntry(b, ray.origin, ray.direction));
      r.body_t = static_cast<float>(t);
    }
  auto dir = [&](std::size_t k) {
    const CameraRays::Ray& r = cr.rays[k];
    return Vec3(r.dx, r.dy, r.dz);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t k =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      if (!ok[k]) continue;
      const std::size_t kx = x + 1 < w ? k + 1 : k - 1;
      const std::size_t ky =
          y + 1 < h ? k + static_cast<std::size_t>(w) : k - static_cast<std::size_t>(w);
      double ifov = 0;
      if (ok[kx]) ifov = std::max(ifov, (dir(kx) - dir(k)).norm());
      if (ok[ky]) ifov = std::max(ifov, (dir(ky) - dir(k)).norm());
      cr.rays[k].ifov = static_cast<float>(ifov);
    }
  cr.bundles = rayBundles(cr);
  return cr;
}

// Axis through the mean origin along the mean direction; radius and spread
// the largest distances of the tile's origins and directions from those,
// rounded up well beyond the rounding of the renderer's rotations.
std::vector<CameraRays::Bundle> rayBundles(const CameraRays& cr) {
  constexpr int kB = CameraRays::kBundle;
  const int w = cr.model.width, h = cr.model.height;
  FTSIM_CHECK(cr.rays.size() == static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
              "ray table does not match its model");
  const int tx = (w + kB - 1) / kB, ty = (h + kB - 1) / kB;
  std::vector<CameraRays::Bundle> out(static_cast<std::size_t>(tx) * static_cast<std::size_t>(ty));
  for (int by = 0; by < ty; ++by)
    for (int bx = 0; bx < tx; ++bx) {
      const int x0 = bx * kB, y0 = by * kB;
      const int x1 = std::min(x0 + kB, w), y1 = std::min(y0 + kB, h);
      auto each = [&](auto&& f) {
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) {
            const CameraRays::Ray& e =
                cr.rays[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                        static_cast<std::size_t>(x)];
            if (e.ifov >= 0) f(Vec3(e.ox, e.oy, e.oz), Vec3(e.dx, e.dy, e.dz));
          }
      };
      Vec3 so = Vec3::Zero(), sd = Vec3::Zero();
      int n = 0;
      each([&](const Vec3& o, const Vec3& d) {
        so += o;
        sd += d;
        ++n;
      });
      CameraRays::Bundle& b = out[static_cast<std::size_t>(by) * static_cast<std::size_t>(tx) +
                                  static_cast<std::size_t>(bx)];
      if (n == 0 || !(sd.norm() > 0)) continue;
      b.apex = so / n;
      b.axis = sd.normalized();
      double r2 = 0, s2 = 0;
      each([&](const Vec3& o, const Vec3& d) {
        r2 = std::max(r2, (o - b.apex).squaredNorm());
        s2 = std::max(s2, (d - b.axis).squaredNorm());
      });
      b.radius = std::sqrt(r2) * (1 + 1e-9) + 1e-9;
      b.spread = std::sqrt(s2) * (1 + 1e-9) + 1e-12;
      b.empty = false;
    }
  return out;
}

StereoRig::StereoRig(std::string name, const CameraMountParams& mount, const RoverParams& rover)
    : name_(std::move(name)), mount_(mount), models_(stereoModels(mount)) {
  FTSIM_CHECK(!mount.validate(), "StereoRig needs a validated mount");
  const std::vector<BodyBox> body = roverBodyBoxes(rover);
  left_ = buildRays(models_.left, body);
  right_ = buildRays(models_.right, body);
}

}  // namespace ftsim::world
