// The rover: settling on the terrain, motions with and without slip,
// odometry and the ground-truth hazard checks.
#include <gtest/gtest.h>

#include <cmath>

#include "ftsim/world/rover.h"
#include "ftsim/world/scene.h"
#include "world_fixtures.h"

namespace ftsim::world {
namespace {

using testing::kDeg;
using vision::Pose;

struct SettleCase {
  Suspension suspension;
  double yaw_deg;
};

class SettleOnSlope : public ::testing::TestWithParam<SettleCase> {};

// On a plane z = gx·x + gy·y: tan(pitch) = −(slope along the heading) and
// tan(roll) = (slope to the left)·cos(pitch) (pitch > 0 nose down, roll > 0
// left side up).
TEST_P(SettleOnSlope, PitchAndRollMatchThePlane) {
  const Scene s = Scene::generate(testing::flatYard(6.0, 12, 40), 1);
  const GroundPlane& g = s.terrain().outside();
  RoverParams rover;
  rover.suspension = GetParam().suspension;
  const double yaw = GetParam().yaw_deg * kDeg;
  const Pose p = settle(s.terrain(), rover, 3.1, 2.9, yaw);
  const double along = g.gx * std::cos(yaw) + g.gy * std::sin(yaw);
  const double left = -g.gx * std::sin(yaw) + g.gy * std::cos(yaw);
  const double pitch = std::atan(-along);
  EXPECT_NEAR(p.pitch, pitch, 2e-5);
  EXPECT_NEAR(p.roll, std::atan(left * std::cos(pitch)), 2e-5);
  EXPECT_DOUBLE_EQ(p.yaw, yaw);
  EXPECT_DOUBLE_EQ(p.x, 3.1);
  // The body frame's origin is on the ground.
  EXPECT_NEAR(p.z, g.at(3.1, 2.9), 1e-5);
  // Body z axis = plane normal.
  const Vec3 n = Vec3(-g.gx, -g.gy, 1).normalized();
  EXPECT_NEAR(p.rotation().col(2).dot(n), 1.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Yaws, SettleOnSlope,
                         ::testing::Values(SettleCase{Suspension::kRockerBogie, 0},
                                           SettleCase{Suspension::kRockerBogie, 40},
                                           SettleCase{Suspension::kRockerBogie, 130},
                                           SettleCase{Suspension::kRockerBogie, -75},
                                           SettleCase{Suspension::kFourCorner, 10},
                                           SettleCase{Suspension::kFourCorner, 220}));

TEST(Settle, ARockUnderTheLeftFrontWheelLiftsThatCorner) {
  const RoverParams rover;
  const double xf = rover.length / 2 - rover.wheel_radius,
               yw = (rover.width - rover.wheel_width) / 2;
  const Scene s =
      Scene::withRocks(testing::flatYard(4.0), 1, {testing::roundRock(2 + xf, 2 + yw, 0.3, 0.12)});
  const Pose p = settle(s.terrain(), rover, 2, 2, 0);
  EXPECT_LT(p.pitch, -1 * kDeg);  // nose up
  EXPECT_GT(p.roll, 1 * kDeg);    // left side up
  // The left rocker line rises by ~h over 3/4 of the wheelbase, the
  // differential averages it with the level right one.
  const double rise = 0.5 * 0.12 / (0.75 * 2 * xf);
  EXPECT_NEAR(p.pitch, -std::atan(rise), 1.5 * kDeg);
  const Pose flat = settle(s.terrain(), rover, 2, 0.9, 0);
  EXPECT_NEAR(flat.pitch, 0, 1e-9);
  EXPECT_NEAR(flat.roll, 0, 1e-9);
}

TEST(Motion, AnArcWithoutSlipEndsAtTheAnalyticPose) {
  const Scene s = Scene::generate(testing::flatYard(10.0), 1);
  const RoverParams rover;
  RoverSim sim(s, rover, noSlip(), 3, 4, 30 * kDeg, 1);
  const double k = 0.5, len = 2.3, psi = 30 * kDeg;
  const MotionOutcome m = sim.execute(Motion::arc(k, len));
  const double x = 3 + (std::sin(psi + k * len) - std::sin(psi)) / k;
  const double y = 4 - (std::cos(psi + k * len) - std::cos(psi)) / k;
  EXPECT_NEAR(m.true_pose.x, x, 1e-9);
  EXPECT_NEAR(m.true_pose.y, y, 1e-9);
  EXPECT_NEAR(m.true_pose.yaw, psi + k * len, 1e-9);
  EXPECT_NEAR(m.odometry_pose.x, x, 1e-9);
  EXPECT_NEAR(m.odometry_pose.y, y, 1e-9);
  EXPECT_NEAR(m.odometry_error, 0, 1e-9);
  EXPECT_NEAR(m.distance, len, 1e-3);  // chords of the 2 cm steps
  EXPECT_EQ(m.hazards, 0u);
  // Backwards along an arc, then a point turn.
  const MotionOutcome b = sim.execute(Motion::arc(-0.25, -1.0));
  const double psi2 = psi + k * len;
  EXPECT_NEAR(b.true_pose.x, x + (std::sin(psi2 + 0.25) - std::sin(psi2)) / -0.25, 1e-9);
  EXPECT_NEAR(b.true_pose.y, y - (std::cos(psi2 + 0.25) - std::cos(psi2)) / -0.25, 1e-9);
  const MotionOutcome t = sim.execute(Motion::pointTurn(-90 * kDeg));
  EXPECT_NEAR(t.true_pose.yaw, std::remainder(psi2 + 0.25 - 90 * kDeg, 2 * std::numbers::pi),
              1e-12);
  EXPECT_DOUBLE_EQ(t.true_pose.x, b.true_pose.x);
  EXPECT_NEAR(t.distance, 0, 1e-12);
  EXPECT_NEAR(sim.pathLength(), m.distance + b.distance, 1e-12);
}

TEST(Motion, ConstantSlipMakesOdometryErrorProportionalToDistance) {
  const Scene s = Scene::generate(testing::flatYard(30.0), 1);
  SlipParams slip = noSlip();
  slip.slip_base = 0.05;
  slip.slip_max = 0.9;
  for (const double d : {1.0, 2.0, 4.0, 8.0}) {
    RoverSim sim(s, RoverParams{}, slip, 5, 15, 0, 1);
    const MotionOutcome m = sim.execute(Motion::straight(d));
    EXPECT_NEAR(m.odometry_error, 0.05 * d, 1e-9) << d;
    EXPECT_NEAR(m.true_pose.x, 5 + 0.95 * d, 1e-9);
    EXPECT_NEAR(m.odometry_pose.x, 5 + d, 1e-9);
    EXPECT_NEAR(m.slip, 0.05, 1e-12);
  }
}

TEST(Motion, NoisySlipErrorGrowsWithDistance) {
  const Scene s = Scene::generate(testing::flatYard(30.0), 1);
  const SlipParams slip;  // defaults: a few percent
  double err[4] = {0, 0, 0, 0};
  constexpr int kSeeds = 24;
  for (int seed = 0; seed < kSeeds; ++seed) {
    RoverSim sim(s, RoverParams{}, slip, 3, 15, 0, 100 + static_cast<std::uint64_t>(seed));
    // 0.35 m arcs, as GESTALT commands them; error after 2, 4, 8 and 16 m.
    int next = 0;
    for (int i = 1; i <= 46; ++i) {
      sim.execute(Motion::arc(i % 2 ? 0.3 : -0.3, 0.35));
      const double driven = 0.35 * i;
      if (next < 4 && driven >= 2.0 * (1 << next) - 1e-9) {
        err[next] += std::hypot(sim.truePose().x - sim.odometryPose().x,
                                sim.truePose().y - sim.odometryPose().y);
        ++next;
      }
    }
  }
  for (double& e : err) e /= kSeeds;
  EXPECT_GT(err[1], 1.5 * err[0]);
  EXPECT_GT(err[2], 1.5 * err[1]);
  EXPECT_GT(err[3], 1.5 * err[2]);
  // "A few percent" of the distance, as the defaults promise.
  EXPECT_GT(err[3] / 16, 0.01);
  EXPECT_LT(err[3] / 16, 0.10);
}

TEST(Motion, UphillPitchAddsSlip) {
  const Scene s = Scene::generate(testing::flatYard(20.0, 10, 0), 1);
  SlipParams slip = noSlip();
  slip.slip_base = 0.02;
  slip.slip_per_pitch = 0.6;
  slip.slip_max = 0.9;
  RoverSim up(s, RoverParams{}, slip, 5, 10, 0, 1);  // facing uphill (east)
  RoverSim down(s, RoverParams{}, slip, 15, 10, std::numbers::pi, 1);
  const MotionOutcome a = up.execute(Motion::straight(3));
  const MotionOutcome b = down.execute(Motion::straight(3));
  EXPECT_NEAR(a.slip, 0.02 + 0.6 * 10 * kDeg, 1e-6);
  EXPECT_NEAR(b.slip, 0.02, 1e-9);
  // Along the slope, the horizontal distance is the driven length · cos(10°).
  EXPECT_NEAR(a.true_pose.x - 5, 3 * (1 - a.slip) * std::cos(10 * kDeg), 1e-4);
  EXPECT_NEAR(a.odometry_pose.x - 5, 3 * std::cos(10 * kDeg), 1e-4);
  EXPECT_NEAR(a.odometry_pose.z - a.true_pose.z, 3 * a.slip * std::sin(10 * kDeg), 1e-3);
}

TEST(Motion, YawDriftTurnsTheTrueHeading) {
  const Scene s = Scene::generate(testing::flatYard(20.0), 1);
  SlipParams slip = noSlip();
  slip.yaw_drift_bias = 0.02;
  RoverSim sim(s, RoverParams{}, slip, 5, 10, 0, 1);
  const MotionOutcome m = sim.execute(Motion::straight(5));
  EXPECT_NEAR(m.true_pose.yaw, 0.1, 1e-9);
  EXPECT_NEAR(m.odometry_pose.yaw, 0, 1e-12);
  EXPECT_NEAR(m.true_pose.y - 10, (1 - std::cos(0.1)) / 0.02, 1e-6);
}

TEST(Motion, PointTurnSlip) {
  const Scene s = Scene::generate(testing::flatYard(10.0), 1);
  SlipParams slip = noSlip();
  slip.turn_slip = 0.1;
  slip.slip_max = 0.9;
  RoverSim sim(s, RoverParams{}, slip, 5, 5, 0, 1);
  const MotionOutcome m = sim.execute(Motion::pointTurn(90 * kDeg));
  EXPECT_NEAR(m.true_pose.yaw, 81 * kDeg, 1e-12);
  EXPECT_NEAR(m.odometry_pose.yaw, 90 * kDeg, 1e-12);
}

TEST(GroundTruth, RockTallerThanTheObstacleHeightUnderTheFootprint) {
  const RoverParams rover;
  const Scene s = Scene::withRocks(testing::flatYard(10.0), 1,
                                   {testing::roundRock(5.0, 5.0, 0.5, 0.25),    // hazard
                                    testing::roundRock(5.0, 7.5, 0.4, 0.15)});  // traversable
  const HazardChecker check(s, rover);
  // Straddling the small rock: no rock hazard.
  PoseCheck c = check.check(settle(s.terrain(), rover, 5.0, 7.5, 0));
  EXPECT_FALSE(c.hazards & kHazardRock);
  EXPECT_EQ(c.rock, -1);
  // Footprint edge just over the big rock's edge.
  c = check.check(settle(s.terrain(), rover, 5.0 - 0.52 - 0.25 + 0.01, 5.0, 0));
  EXPECT_TRUE(c.hazards & kHazardRock);
  EXPECT_EQ(c.rock, 0);
  EXPECT_EQ(c.nearest_hazard, 0);
  // 0.30 m short of it: no hazard, and that distance to it.
  c = check.check(settle(s.terrain(), rover, 5.0 - 0.52 - 0.25 - 0.30, 5.0, 0));
  EXPECT_EQ(c.hazards, 0u);
  EXPECT_NEAR(c.nearest_hazard, 0.30, 0.005);
}

TEST(GroundTruth, BellyContactAndTilt) {
  const RoverParams rover;
  // A 0.19 m rock (below obst-height) under the belly centre of a rover whose
  // clearance is 0.15 m: belly contact without a rock hazard.
  RoverParams low = rover;
  low.clearance = 0.15;
  const Scene s =
      Scene::withRocks(testing::flatYard(10.0), 1, {testing::roundRock(5, 5, 0.3, 0.19)});
  PoseCheck c = HazardChecker(s, low).check(settle(s.terrain(), low, 5, 5, 0));
  EXPECT_EQ(c.hazards, static_cast<unsigned>(kHazardBelly));
  EXPECT_NEAR(c.belly_gap, 0.15 - 0.19, 0.003);
  c = HazardChecker(s, rover).check(settle(s.terrain(), rover, 5, 5, 0));
  EXPECT_EQ(c.hazards, 0u);
  EXPECT_NEAR(c.belly_gap, 0.01, 0.003);
  // A 30° slope tilts beyond max-pitch (25°); 20° does not.
  const Scene steep = Scene::generate(testing::flatYard(6.0, 30, 0), 1);
  c = HazardChecker(steep, rover).check(settle(steep.terrain(), rover, 3, 3, 0.4));
  EXPECT_TRUE(c.hazards & kHazardTilt);
  EXPECT_NEAR(c.tilt, 30 * kDeg, 1e-6);
  const Scene mild = Scene::generate(testing::flatYard(6.0, 20, 0), 1);
  c = HazardChecker(mild, rover).check(settle(mild.terrain(), rover, 3, 3, 0.4));
  EXPECT_EQ(c.hazards, 0u);
}

TEST(GroundTruth, MotionOutcomeReportsWhereTheHazardWasEnteredAndTheGoal) {
  const RoverParams rover;
  const Scene s =
      Scene::withRocks(testing::flatYard(10.0), 1, {testing::roundRock(5.0, 5.0, 0.5, 0.3)});
  RoverSim sim(s, rover, noSlip(), 2.0, 5.0, 0, 1, Vec2(8.0, 5.0));
  EXPECT_NEAR(sim.distanceToGoal(), 6.0, 1e-12);
  const MotionOutcome m = sim.execute(Motion::straight(2.0));
  // The front of the footprint (x + 0.52) reaches the rock (x 4.75) after 2.23 m:
  // not yet; closest approach 0.23 m.
  EXPECT_EQ(m.hazards, 0u);
  EXPECT_NEAR(m.nearest_hazard, 0.23, 0.005);
  EXPECT_NEAR(m.distance_to_goal, 4.0, 1e-9);
  const MotionOutcome n = sim.execute(Motion::straight(1.0));
  EXPECT_TRUE(n.hazards & kHazardRock);
  EXPECT_NEAR(n.hazard_at, 0.23, 0.021);  // within one 2 cm step
  EXPECT_EQ(n.hazard_rock, 0);
  EXPECT_NEAR(n.path_length, 3.0, 0.02);
  EXPECT_EQ(n.path.size(), n.odometry_path.size());
  EXPECT_EQ(n.path.size(), 50u);
}

TEST(Motion, DeterministicInTheSeed) {
  const Scene s = Scene::generate(testing::rockyYard(6.0, 0.1), 3);
  auto run = [&](std::uint64_t seed) {
    RoverSim sim(s, RoverParams{}, SlipParams{}, 1, 3, 0, seed);
    for (int i = 0; i < 8; ++i) sim.execute(Motion::arc(0.2, 0.35));
    return sim.truePose();
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

}  // namespace
}  // namespace ftsim::world
