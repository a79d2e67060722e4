// The simulated rover: its body (the seed's Table 1 dimensions), its pose
// settled on the terrain from wheel contacts, blind motions executed with
// slip, the wheel-odometry estimate, and the ground-truth hazard checks.
//
// Wheels. Six wheels rocker-bogie style (the default) or four corner wheels.
// Wheel hubs sit at body x = ±(length/2 − wheel radius) (and 0 for the middle
// pair), y = ±(width − wheel width)/2. A wheel is a cylinder in the body's
// attitude: its hub rises until 9 points of its lower rim (±80° about
// straight down), on the tread's middle and both edges, clear the terrain.
// Rocker-bogie: on each side the bogie pivot is the midpoint of the middle
// and rear hubs, and the rocker line joins it to the front hub, crossing body
// x = 0 at the rocker pivot. The differential makes the body's forward axis
// the mean of the two rocker lines and its lateral axis the line between the
// two rocker pivots. Four-corner: the same with each side's line joining its
// front and rear hubs (pivot at their midpoint). The body frame's origin is
// one wheel radius below the pivots' midpoint (on the ground) under the body
// centre; the heading (yaw) is the commanded one. Four fixed-point iterations
// refine the attitude the hub positions depend on. On a plane both
// suspensions give the plane's exact pitch, roll and height.
//
// Motions. An arc of curvature κ [1/m] (+ turns left) and signed length s
// [m] (< 0 drives backward), or a point turn by an angle [rad] (+ is
// counter-clockwise), integrated in steps of `step`. Slip (drawn once per
// motion): true length s_true = s_cmd·(1 − slip), slip = clamp(s0 +
// s1·max(0, uphill pitch) + σ·N(0, 1), slip-min, slip-max), evaluated at
// each step's pitch; true heading change κ·s_true + drift·|s_true| with
// drift = bias + σ_drift·N(0, 1) [rad/m]; a point turn achieves
// angle·(1 − turn slip). Steps advance along exact circular chords, so an
// arc without slip on flat ground ends exactly at the analytic pose.
//
// Odometry. The estimate integrates the commanded motion (κ, s_cmd, angle)
// from the start pose with the attitude (pitch, roll) measured exactly, as an
// inclinometer/IMU would: x, y, yaw and z are dead-reckoned, roll and pitch
// are copied from the true pose.
//
// Ground truth at a pose: a rock taller than `obst-height` whose footprint
// meets the rover's length × width footprint (rock hazard), the terrain
// under the belly (length × (width − 2·wheel width)) rising above
// `clearance` (belly contact), or a tilt beyond `max-pitch-deg` (tilt).
//
// RoverSim holds a pointer to its scene (which must outlive it) and is not
// thread-safe; HazardChecker::check and settle() are pure.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/base/random.h"
#include "ftsim/vision/pose.h"
#include "ftsim/world/scene.h"

namespace ftsim::world {

enum class Suspension { kRockerBogie, kFourCorner };
std::span<const EnumName<Suspension>> enumNames(Suspension);

struct RoverParams {
  double length = 1.04;         ///< [m] rover length (Table 1 rover-length)
  double width = 0.84;          ///< [m] rover width (Table 1 rover-width)
  double wheel_radius = 0.10;   ///< [m] (Table 1 wheel-radius)
  double wheel_width = 0.12;    ///< [m] tread width
  double clearance = 0.20;      ///< [m] belly height above the ground
  double obst_height = 0.20;    ///< [m] tallest traversable obstacle (Table 1 obst-height)
  double max_pitch_deg = 25.0;  ///< [deg] largest safe tilt (Table 1 max-pitch)
  double body_height = 0.30;    ///< [m] height of the body box above the belly
  Suspension suspension = Suspension::kRockerBogie;
  double mast_x = 0.30;        ///< [m] mast position along the body
  double mast_height = 1.25;   ///< [m] top of the mast above the ground
  double mast_width = 0.06;    ///< [m]
  double step = 0.02;          ///< [m] integration step of a drive
  double turn_step_deg = 2.0;  ///< [deg] integration step of a point turn

  template <class V>
  void visit(V& v) {
    v("length", length, "m", "rover length (seed Table 1 rover-length)");
    v("width", width, "m", "rover width (seed Table 1 rover-width)");
    v("wheel-radius", wheel_radius, "m", "wheel radius (seed Table 1 wheel-radius)");
    v("wheel-width", wheel_width, "m", "wheel tread width");
    v("clearance", clearance, "m", "belly height above the ground");
    v("obst-height", obst_height, "m",
      "tallest traversable obstacle (seed Table 1 obst-height); taller rocks under the "
      "footprint are hazards");
    v("max-pitch-deg", max_pitch_deg, "deg",
      "largest safe tilt (seed Table 1 max-pitch); more is a hazard");
    v("body-height", body_height, "m", "height of the body box above the belly (shadows)");
    v("suspension", suspension, "", "rocker-bogie (6 wheels) or four-corner (4 wheels)");
    v("mast-x", mast_x, "m", "mast position along the body (shadows)");
    v("mast-height", mast_height, "m", "top of the mast above the ground (shadows)");
    v("mast-width", mast_width, "m", "mast width (shadows)");
    v("step", step, "m", "integration step of a drive");
    v("turn-step-deg", turn_step_deg, "deg", "integration step of a point turn");
  }
  ParamCheck validate() const;
};

struct SlipParams {
  double slip_base = 0.03;        ///< s0: slip on level ground
  double slip_per_pitch = 0.5;    ///< s1 [1/rad]: extra slip per radian of uphill pitch
  double slip_sigma = 0.02;       ///< σ of the per-motion slip noise
  double slip_min = -0.05;        ///< lower clamp (< 0: the wheels skid forward)
  double slip_max = 0.9;          ///< upper clamp
  double yaw_drift_bias = 0.0;    ///< [rad/m] mean heading drift per metre driven
  double yaw_drift_sigma = 0.01;  ///< [rad/m] σ of the per-motion heading drift
  double turn_slip = 0.02;        ///< fraction of a point turn lost
  double turn_slip_sigma = 0.02;  ///< σ of the per-turn loss

  template <class V>
  void visit(V& v) {
    v("slip-base", slip_base, "", "slip s0 on level ground (s_true = s_cmd (1 - slip))");
    v("slip-per-pitch", slip_per_pitch, "1/rad", "slip s1 added per radian of uphill pitch");
    v("slip-sigma", slip_sigma, "", "standard deviation of the slip noise, drawn per motion");
    v("slip-min", slip_min, "", "lower clamp of the slip");
    v("slip-max", slip_max, "", "upper clamp of the slip");
    v("yaw-drift-bias", yaw_drift_bias, "rad/m", "mean heading drift per metre driven");
    v("yaw-drift-sigma", yaw_drift_sigma, "rad/m",
      "standard deviation of the heading drift per metre, drawn per motion");
    v("turn-slip", turn_slip, "", "fraction of a commanded point turn not achieved");
    v("turn-slip-sigma", turn_slip_sigma, "", "standard deviation of that fraction, per turn");
  }
  ParamCheck validate() const;
};

/// No slip, no drift: true motion = commanded motion.
SlipParams noSlip();

struct Motion {
  enum class Kind { kArc, kPointTurn };
  Kind kind = Kind::kArc;
  double curvature = 0;  ///< [1/m] arc curvature, > 0 turns left
  double length = 0;     ///< [m] arc length, < 0 drives backward
  double angle = 0;      ///< [rad] point turn, > 0 counter-clockwise

  static Motion arc(double curvature, double length) { return {Kind::kArc, curvature, length, 0}; }
  static Motion straight(double length) { return arc(0, length); }
  static Motion pointTurn(double angle) { return {Kind::kPointTurn, 0, 0, angle}; }
  /// "arc 0.5 0.35", "straight 1", "turn 90" (degrees), as parseMotions reads it.
  std::string text() const;
};

/// Hazard bits.
enum Hazard : unsigned { kHazardRock = 1u, kHazardBelly = 2u, kHazardTilt = 4u };
/// "none", or the set bits joined with '+': "rock+belly".
std::string hazardText(unsigned hazards);

/// Ground truth at one pose.
struct PoseCheck {
  unsigned hazards = 0;  ///< Hazard bits
  int rock = -1;         ///< index of the tallest hazardous rock under the footprint, or −1
  double belly_gap =
      std::numeric_limits<double>::infinity();  ///< [m] min belly clearance (< 0: contact)
  double tilt = 0;                              ///< [rad] from vertical
  /// [m] distance from the footprint to the nearest rock taller than
  /// obst-height (0 when one is under it; ∞ when there is none).
  double nearest_hazard = std::numeric_limits<double>::infinity();
};

/// Pose of the rover settled on the terrain at (x, y) with heading `yaw`.
vision::Pose settle(const Terrain& terrain, const RoverParams& rover, double x, double y,
                    double yaw);

/// Ground-truth checks of one scene for one rover (keeps the hazardous rocks).
class HazardChecker {
 public:
  HazardChecker(const Scene& scene, const RoverParams& rover);
  PoseCheck check(const vision::Pose& pose) const;

 private:
  const Scene* scene_;
  RoverParams rover_;
  std::vector<int> hazardous_;  // rocks taller than obst-height
};

/// What one motion did, by ground truth.
struct MotionOutcome {
  Motion motion;
  vision::Pose true_pose;      ///< after the motion
  vision::Pose odometry_pose;  ///< after the motion
  double slip = 0;             ///< mean slip over the motion's steps
  double yaw_drift = 0;        ///< [rad/m] heading drift of this motion
  double distance = 0;         ///< [m] true distance driven in this motion (3D)
  unsigned hazards = 0;        ///< Hazard bits entered at any step of the motion
  double hazard_at = std::numeric_limits<double>::quiet_NaN();  ///< [m] driven when first entered
  int hazard_rock = -1;  ///< the rock of the first rock hazard, or −1
  double min_belly_gap = std::numeric_limits<double>::infinity();      ///< [m] over the motion
  double max_tilt = 0;                                                 ///< [rad] over the motion
  double nearest_hazard = std::numeric_limits<double>::infinity();     ///< [m] closest approach
  double distance_to_goal = std::numeric_limits<double>::quiet_NaN();  ///< [m] after (horizontal)
  double path_length = 0;                   ///< [m] true distance driven since the start (3D)
  double odometry_error = 0;                ///< [m] horizontal |true − odometry| after the motion
  std::vector<vision::Pose> path;           ///< true pose after each integration step
  std::vector<vision::Pose> odometry_path;  ///< odometry pose after each integration step
};

class RoverSim {
 public:
  /// The rover settled at (x, y) heading `yaw` [rad]; slip noise from `seed`.
  RoverSim(const Scene& scene, const RoverParams& rover, const SlipParams& slip, double x, double y,
           double yaw, std::uint64_t seed, std::optional<Vec2> goal = std::nullopt);

  const vision::Pose& truePose() const { return true_; }
  const vision::Pose& odometryPose() const { return odo_; }
  double pathLength() const { return path_length_; }
  /// Ground truth at the current true pose.
  PoseCheck check() const { return checker_.check(true_); }
  /// Horizontal distance from the true position to the goal [m] (NaN: no goal).
  double distanceToGoal() const;

  /// Executes one motion with slip; returns the ground truth.
  MotionOutcome execute(const Motion& motion);

 private:
  const Scene* scene_;
  RoverParams rover_;
  SlipParams slip_;
  HazardChecker checker_;
  Rng rng_;
  std::optional<Vec2> goal_;
  vision::Pose true_, odo_;
  double path_length_ = 0;
};

}  // namespace ftsim::world
