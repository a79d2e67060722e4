#include "ftsim/world/rover.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "ftsim/base/check.h"

namespace ftsim::world {
namespace {

using vision::Mat3;
using vision::Pose;

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr std::array<EnumName<Suspension>, 2> kSuspensionNames{
    {{Suspension::kRockerBogie, "rocker-bogie"}, {Suspension::kFourCorner, "four-corner"}}};

// Height of a wheel hub at (x, y) whose wheel — a cylinder of the rover's
// radius and tread width, its circle in the body's x–z plane (`rot` is the
// body attitude) — rests on the terrain: the lowest hub for which 9 points of
// the lower rim (±80° about straight down, along the tread's middle and both
// edges) clear the ground. On a plane the rim touches at its lowest point,
// one radius from the hub along the body z axis.
double hubHeight(const Terrain& t, const RoverParams& p, double x, double y, const Mat3& rot) {
  const double r = p.wheel_radius;
  const Vec3 bx = rot.col(0), by = rot.col(1), bz = rot.col(2);
  double z = -kInf;
  for (int a = -4; a <= 4; ++a) {
    const double th = a * (20 * kDeg);
    const Vec3 rim = r * (std::sin(th) * bx - std::cos(th) * bz);
    for (int b = -1; b <= 1; ++b) {
      const Vec3 q = rim + (0.5 * p.wheel_width * b) * by;
      z = std::max(z, t.height(x + q.x(), y + q.y()) - q.z());
    }
  }
  return z;
}

double wrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

double sinc(double x) { return std::abs(x) < 1e-4 ? 1 - x * x / 6 : std::sin(x) / x; }

// Moves a planar pose along an exact circular chord: horizontal arc length
// `ds`, heading change `dpsi`.
void advance(Pose& p, double ds, double dpsi) {
  const double chord = ds * sinc(dpsi / 2);
  p.x += chord * std::cos(p.yaw + dpsi / 2);
  p.y += chord * std::sin(p.yaw + dpsi / 2);
  p.yaw = wrapAngle(p.yaw + dpsi);
}

// Distance from a body-frame point to the footprint rectangle [m].
double rectDistance(const Vec2& b, double hl, double hw) {
  const double dx = std::max(std::abs(b.x()) - hl, 0.0), dy = std::max(std::abs(b.y()) - hw, 0.0);
  return std::hypot(dx, dy);
}

double segmentDistanceToOrigin(const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp(-a.dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab).norm();
}

// Whether the footprint polygon `corners` (world xy, in order) meets the rock's
// elliptical footprint: in the rock's normalised frame the ellipse is the unit
// disc and the rectangle a parallelogram.
bool footprintMeetsRock(const std::array<Vec2, 4>& corners, const Rock& r) {
  std::array<Vec2, 4> q;
  for (int i = 0; i < 4; ++i) q[i] = r.normalized(corners[i].x(), corners[i].y());
  bool inside = true;
  double sign = 0;
  for (int i = 0; i < 4; ++i) {
    const Vec2 a = q[i], b = q[(i + 1) % 4];
    const double cross = a.x() * (b.y() - a.y()) - a.y() * (b.x() - a.x());
    if (sign == 0) sign = cross;
    if (cross * sign < 0) inside = false;
    if (segmentDistanceToOrigin(a, b) <= 1) return true;
  }
  return inside;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

std::span<const EnumName<Suspension>> enumNames(Suspension) { return kSuspensionNames; }

ParamCheck RoverParams::validate() const {
  return firstError({
      checkRange("length", length, 0.1, 10.0),
      checkRange("width", width, 0.1, 10.0),
      checkThat(wheel_radius > 0 && 2 * wheel_radius < length, "wheel-radius", wheel_radius,
                "a value > 0 and < length/2"),
      checkThat(wheel_width > 0 && 2 * wheel_width < width, "wheel-width", wheel_width,
                "a value > 0 and < width/2"),
      checkRange("clearance", clearance, 0.0, 5.0),
      checkRange("obst-height", obst_height, 0.0, 5.0),
      checkRange("max-pitch-deg", max_pitch_deg, 1.0, 89.0),
      checkRange("body-height", body_height, 0.0, 5.0),
      checkThat(mast_x >= -length / 2 && mast_x <= length / 2, "mast-x", mast_x,
                "a position within the body (|mast-x| <= length/2)"),
      checkRange("mast-height", mast_height, 0.0, 10.0),
      checkRange("mast-width", mast_width, 0.0, 1.0),
      checkRange("step", step, 0.001, 1.0),
      checkRange("turn-step-deg", turn_step_deg, 0.1, 90.0),
  });
}

ParamCheck SlipParams::validate() const {
  return firstError({
      checkRange("slip-base", slip_base, -0.5, 0.99),
      checkRange("slip-per-pitch", slip_per_pitch, 0.0, 20.0),
      checkRange("slip-sigma", slip_sigma, 0.0, 1.0),
      checkRange("slip-min", slip_min, -0.5, 0.99),
      checkThat(slip_max >= slip_min && slip_max <= 0.99, "slip-max", slip_max,
                "a value >= slip-min and <= 0.99"),
      checkRange("yaw-drift-bias", yaw_drift_bias, -1.0, 1.0),
      checkRange("yaw-drift-sigma", yaw_drift_sigma, 0.0, 1.0),
      checkRange("turn-slip", turn_slip, -0.5, 0.99),
      checkRange("turn-slip-sigma", turn_slip_sigma, 0.0, 1.0),
  });
}

SlipParams noSlip() {
  SlipParams s;
  s.slip_base = s.slip_per_pitch = s.slip_sigma = 0;
  s.slip_min = s.slip_max = 0;
  s.yaw_drift_bias = s.yaw_drift_sigma = 0;
  s.turn_slip = s.turn_slip_sigma = 0;
  return s;
}

std::string Motion::text() const {
  if (kind == Kind::kPointTurn) return "turn " + fmt("%.6g", angle / kDeg);
  if (curvature == 0) return "straight " + fmt("%.6g", length);
  return "arc " + fmt("%.6g", curvature) + " " + fmt("%.6g", length);
}

std::string hazardText(unsigned h) {
  if (h == 0) return "none";
  std::string s;
  if (h & kHazardRock) s += "rock";
  if (h & kHazardBelly) s += s.empty() ? "belly" : "+belly";
  if (h & kHazardTilt) s += s.empty() ? "tilt" : "+tilt";
  return s;
}

Pose settle(const Terrain& terrain, const RoverParams& p, double x, double y, double yaw) {
  const double r = p.wheel_radius;
  const double xf = p.length / 2 - r, yw = (p.width - p.wheel_width) / 2;
  const bool six = p.suspension == Suspension::kRockerBogie;
  Pose pose{x, y, terrain.height(x, y), 0, 0, yaw};
  for (int iter = 0; iter < 4; ++iter) {
    const Mat3 rot = pose.rotation();
    auto hub = [&](double bx, double by) {
      const Vec3 h = rot * Vec3(bx, by, r) + Vec3(x, y, 0);
      return Vec3(h.x(), h.y(), hubHeight(terrain, p, h.x(), h.y(), rot));
    };
    Vec3 pivot[2], line[2];
    for (int side = 0; side < 2; ++side) {
      const double by = side == 0 ? yw : -yw;
      const Vec3 front = hub(xf, by), rear = hub(-xf, by);
      if (six) {
        // Bogie pivot between the middle and rear hubs (at −xf/2); the rocker
        // line joins it to the front hub and crosses body x = 0 a third of
        // the way along.
        const Vec3 bogie = 0.5 * (hub(0, by) + rear);
        line[side] = front - bogie;
        pivot[side] = bogie + line[side] / 3.0;
      } else {
        line[side] = front - rear;
        pivot[side] = 0.5 * (front + rear);
      }
    }
    const Vec3 f = line[0] + line[1];
    const Vec3 lat = pivot[0] - pivot[1];
    const Vec3 zb = f.cross(lat).normalized();
    const Vec3 xb = (f - f.dot(zb) * zb).normalized();
    const Vec3 yb = zb.cross(xb);
    const Vec3 centre = 0.5 * (pivot[0] + pivot[1]);
    pose.pitch = -std::asin(std::clamp(xb.z(), -1.0, 1.0));
    pose.roll = std::atan2(yb.z(), zb.z());
    pose.z = centre.z() - r * zb.z();
  }
  return pose;
}

HazardChecker::HazardChecker(const Scene& scene, const RoverParams& rover)
    : scene_(&scene), rover_(rover) {
  const auto& rocks = scene.rocks();
  for (std::size_t i = 0; i < rocks.size(); ++i)
    if (rocks[i].height > rover.obst_height) hazardous_.push_back(static_cast<int>(i));
}

PoseCheck HazardChecker::check(const Pose& pose) const {
  PoseCheck c;
  const RoverParams& p = rover_;
  const double hl = p.length / 2, hw = p.width / 2;
  const Mat3 rot = pose.rotation();
  // Tilt: angle of the body z axis from vertical.
  c.tilt = std::acos(std::clamp(rot(2, 2), -1.0, 1.0));
  if (c.tilt > p.max_pitch_deg * kDeg) c.hazards |= kHazardTilt;

  // Belly: the terrain under the belly against the belly plane.
  const Terrain& t = scene_->terrain();
  const double bw = hw - p.wheel_width;
  const int nx = std::max(2, static_cast<int>(std::ceil(p.length / 0.04)) + 1);
  const int ny = std::max(2, static_cast<int>(std::ceil(2 * bw / 0.04)) + 1);
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b) {
      const Vec3 wpt =
          pose.toWorld(Vec3(-hl + 2 * hl * a / (nx - 1), -bw + 2 * bw * b / (ny - 1), 0));
      const Vec3 ground(wpt.x(), wpt.y(), t.height(wpt.x(), wpt.y()));
      c.belly_gap = std::min(c.belly_gap, p.clearance - pose.toBody(ground).z());
    }
  if (c.belly_gap < 0) c.hazards |= kHazardBelly;

  // Rocks taller than obst-height: under the footprint, or how far.
  std::array<Vec2, 4> corners;
  const double sx[4] = {hl, -hl, -hl, hl}, sy[4] = {hw, hw, -hw, -hw};
  for (int i = 0; i < 4; ++i) corners[i] = pose.toWorld(Vec3(sx[i], sy[i], 0)).head<2>();
  const double cy = std::cos(pose.yaw), sy_ = std::sin(pose.yaw);
  auto toBody2 = [&](double x, double y) {
    const double dx = x - pose.x, dy = y - pose.y;
    return Vec2(dx * cy + dy * sy_, -dx * sy_ + dy * cy);
  };
  double tallest = -1;
  for (const int i : hazardous_) {
    const Rock& r = scene_->rocks()[static_cast<std::size_t>(i)];
    const double reach = rectDistance(toBody2(r.x, r.y), hl, hw) - r.semi_major;
    if (reach > c.nearest_hazard) continue;
    if (footprintMeetsRock(corners, r)) {
      c.nearest_hazard = 0;
      if (r.height > tallest) {
        tallest = r.height;
        c.rock = i;
      }
      continue;
    }
    // Outside: the nearest of 32 points of the footprint ellipse's outline.
    const double co = std::cos(r.orientation), so = std::sin(r.orientation);
    for (int k = 0; k < 32; ++k) {
      const double a = 2 * std::numbers::pi * k / 32;
      const double ex = r.semi_major * std::cos(a), ey = r.semi_minor * std::sin(a);
      const Vec2 b = toBody2(r.x + ex * co - ey * so, r.y + ex * so + ey * co);
      c.nearest_hazard = std::min(c.nearest_hazard, rectDistance(b, hl, hw));
    }
  }
  if (c.rock >= 0) c.hazards |= kHazardRock;
  return c;
}

RoverSim::RoverSim(const Scene& scene, const RoverParams& rover, const SlipParams& slip, double x,
                   double y, double yaw, std::uint64_t seed, std::optional<Vec2> goal)
    : scene_(&scene),
      rover_(rover),
      slip_(slip),
      checker_(scene, rover),
      rng_(subSeed(seed, Stream::kSlip)),
      goal_(goal) {
  true_ = settle(scene.terrain(), rover_, x, y, yaw);
  odo_ = true_;
}

double RoverSim::distanceToGoal() const {
  if (!goal_) return std::numeric_limits<double>::quiet_NaN();
  return std::hypot(goal_->x() - true_.x, goal_->y() - true_.y);
}

MotionOutcome RoverSim::execute(const Motion& m) {
  MotionOutcome out;
  out.motion = m;
  FTSIM_CHECK(std::isfinite(m.curvature) && std::isfinite(m.length) && std::isfinite(m.angle),
              "a motion must be finite");
  // Per-motion draws, always all three and in this order.
  const double n_slip = rng_.normal(), n_drift = rng_.normal(), n_turn = rng_.normal();
  const Terrain& terrain = scene_->terrain();
  double driven = 0, slip_sum = 0;
  int steps = 0;
  auto record = [&](const Pose& before) {
    const double d = (true_.position() - before.position()).norm();
    driven += d;
    const PoseCheck c = checker_.check(true_);
    if (c.hazards && !out.hazards) {
      out.hazard_at = driven;
      out.hazard_rock = c.rock;
    }
    if (c.rock >= 0 && out.hazard_rock < 0) out.hazard_rock = c.rock;
    out.hazards |= c.hazards;
    out.min_belly_gap = std::min(out.min_belly_gap, c.belly_gap);
    out.max_tilt = std::max(out.max_tilt, c.tilt);
    out.nearest_hazard = std::min(out.nearest_hazard, c.nearest_hazard);
    out.path.push_back(true_);
    out.odometry_path.push_back(odo_);
  };

  if (m.kind == Motion::Kind::kArc) {
    out.yaw_drift = slip_.yaw_drift_bias + slip_.yaw_drift_sigma * n_drift;
    const double dir = m.length >= 0 ? 1.0 : -1.0;
    double remaining = std::abs(m.length);
    while (remaining > 1e-12) {
      const double ds_cmd = dir * std::min(rover_.step, remaining);
      remaining -= std::abs(ds_cmd);
      const double uphill = dir > 0 ? -true_.pitch : true_.pitch;
      const double slip =
          std::clamp(slip_.slip_base + slip_.slip_per_pitch * std::max(0.0, uphill) +
                         slip_.slip_sigma * n_slip,
                     slip_.slip_min, slip_.slip_max);
      slip_sum += slip;
      ++steps;
      const double ds = ds_cmd * (1 - slip);
      const double level = std::cos(true_.pitch);  // surface length → horizontal
      // Odometry: the commanded step with the measured attitude.
      const double odo_z_step = -ds_cmd * std::sin(true_.pitch);
      advance(odo_, ds_cmd * level, m.curvature * ds_cmd);
      odo_.z += odo_z_step;
      const Pose before = true_;
      Pose next = true_;
      advance(next, ds * level, m.curvature * ds + out.yaw_drift * std::abs(ds));
      true_ = settle(terrain, rover_, next.x, next.y, next.yaw);
      odo_.roll = true_.roll;
      odo_.pitch = true_.pitch;
      record(before);
    }
  } else {
    const double loss = std::clamp(slip_.turn_slip + slip_.turn_slip_sigma * n_turn, slip_.slip_min,
                                   slip_.slip_max);
    const double achieved = m.angle * (1 - loss);
    const int n = std::max(
        1, static_cast<int>(std::ceil(std::abs(achieved) / (rover_.turn_step_deg * kDeg))));
    const double yaw0 = true_.yaw, odo_yaw0 = odo_.yaw;
    for (int k = 1; k <= n; ++k) {
      const Pose before = true_;
      true_ = settle(terrain, rover_, true_.x, true_.y, wrapAngle(yaw0 + achieved * k / n));
      odo_.yaw = wrapAngle(odo_yaw0 + m.angle * k / n);
      odo_.roll = true_.roll;
      odo_.pitch = true_.pitch;
      record(before);
    }
    slip_sum = loss;
    steps = 1;
  }
  out.slip = steps ? slip_sum / steps : 0;
  out.distance = driven;
  path_length_ += driven;
  out.path_length = path_length_;
  out.true_pose = true_;
  out.odometry_pose = odo_;
  out.distance_to_goal = distanceToGoal();
  out.odometry_error = std::hypot(true_.x - odo_.x, true_.y - odo_.y);
  return out;
}

}  // namespace ftsim::world
