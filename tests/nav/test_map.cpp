// The moment grid: placement, points in world cells, scrolling, max-idles,
// grid-dist-timeout.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "ftsim/nav/gestalt.h"
#include "nav_test_util.h"

namespace ftsim::nav {
namespace {

using test::centredParams;

double totalPoints(const MapState& m) {
  double n = 0;
  for (const auto& c : m.moments) n += c.n;
  return n;
}

TEST(GestaltMap, InitCentresTheGridOnTheRover) {
  const GestaltParams p;  // Table 1 bounds: lattice anchored at (0, 0), 50 × 50 cells of 0.2 m
  vision::Pose pose;
  pose.x = 3.33;
  pose.y = -1.05;
  const MapState m = initMap(p, pose);
  EXPECT_EQ(m.xelts, 50);
  EXPECT_EQ(m.yelts, 50);
  ASSERT_TRUE(m.consistent());
  int ix = 0, iy = 0;
  ASSERT_TRUE(m.cellOf(pose.x, pose.y, &ix, &iy));
  EXPECT_EQ(ix, 25);
  EXPECT_EQ(iy, 25);
  // Cell edges stay on the x0 + k·xstep lattice.
  EXPECT_NEAR(std::remainder(m.cellCenterX(0) - 0.1, 0.2), 0.0, 1e-12);
  for (std::size_t i = 0; i < m.cellCount(); ++i) {
    EXPECT_EQ(m.unknown[i], 1);
    EXPECT_EQ(m.goodness[i], 11);
    EXPECT_EQ(m.certainty[i], 0);
  }
}

TEST(GestaltMap, RoverFramePointsLandInTheirWorldCell) {
  const GestaltParams p = centredParams();
  vision::Pose pose;
  pose.x = 1.3;
  pose.y = -0.7;
  pose.z = 0.4;
  pose.yaw = 0.9;
  pose.pitch = 0.05;
  pose.roll = -0.03;
  const Eigen::Vector3f body(2.0f, 0.5f, -0.3f);
  const vision::Vec3 world = pose.toWorld(body.cast<double>());
  const std::vector<Eigen::Vector3f> pts = {body};
  const GestaltOutput out = gestaltStep(p, initMap(p, pose), pts, pose, {5, 5});
  EXPECT_EQ(out.work.xyz_points, 1u);
  EXPECT_EQ(out.work.points_added, 1u);
  int ix = 0, iy = 0;
  ASSERT_TRUE(out.map.cellOf(world.x(), world.y(), &ix, &iy));
  const CellMoments& c = out.map.moments[out.map.index(ix, iy)];
  EXPECT_EQ(c.n, 1);
  // (The map frame is single precision, as the seed's float XYZ map.)
  EXPECT_NEAR(c.sx + out.map.cellCenterX(ix), world.x(), 1e-6);
  EXPECT_NEAR(c.sy + out.map.cellCenterY(iy), world.y(), 1e-6);
  EXPECT_NEAR(c.sz, world.z(), 1e-6);
  EXPECT_DOUBLE_EQ(c.sxz, c.sx * c.sz);
  EXPECT_EQ(totalPoints(out.map), 1.0);
}

TEST(GestaltMap, OffGridAndNonFinitePointsAreDroppedAndCounted) {
  const GestaltParams p = centredParams();
  const std::vector<Eigen::Vector3f> pts = {
      {1, 0, 0}, {40, 0, 0}, {0, -40, 0}, {std::nanf(""), 0, 0}, {1, 1, INFINITY}};
  const GestaltOutput out = gestaltStep(p, initMap(p, {}), pts, {}, {5, 0});
  EXPECT_EQ(out.work.xyz_points, 5u);
  EXPECT_EQ(out.work.points_added, 1u);
  EXPECT_EQ(out.work.points_off_grid, 4u);
  EXPECT_EQ(totalPoints(out.map), 1.0);
}

TEST(GestaltMap, ScrollingKeepsDataInItsWorldPosition) {
  GestaltParams p = centredParams();
  p.grid_dist_timeout = 5.0;
  // Points on a small patch 1.5 m ahead and 0.5 m left of the rover.
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) pts.emplace_back(1.31f + 0.04f * i, 0.31f + 0.04f * j, 0.05f);
  const GestaltOutput first = gestaltStep(p, initMap(p, {}), pts, {}, {5, 0});
  const MapState& before = first.map;

  vision::Pose moved;
  moved.x = 1.03;  // 5 cells east, 3 cells north
  moved.y = 0.61;
  moved.yaw = 0.4;
  const GestaltOutput second = gestaltStep(p, before, {}, moved, {5, 0});
  const MapState& after = second.map;
  EXPECT_EQ(after.origin_ix - before.origin_ix, 5);
  EXPECT_EQ(after.origin_iy - before.origin_iy, 3);
  int rx = 0, ry = 0;
  ASSERT_TRUE(after.cellOf(moved.x, moved.y, &rx, &ry));
  EXPECT_EQ(rx, after.xelts / 2);
  EXPECT_EQ(ry, after.yelts / 2);
  EXPECT_EQ(second.work.cells_scrolled_in, 50u * 50u - 45u * 47u);
  // Every cell of data is still at the same world position, untouched.
  int cells_with_data = 0;
  for (int iy = 0; iy < before.yelts; ++iy)
    for (int ix = 0; ix < before.xelts; ++ix) {
      const CellMoments& c = before.moments[before.index(ix, iy)];
      if (c.n == 0) continue;
      ++cells_with_data;
      const std::size_t j = test::cellAt(after, before.cellCenterX(ix), before.cellCenterY(iy));
      EXPECT_EQ(after.moments[j], c);
      EXPECT_EQ(after.idle[j], 1u);
    }
  EXPECT_GT(cells_with_data, 1);
  EXPECT_EQ(totalPoints(after), 100.0);

  // Scrolling far enough drops it all.
  GestaltParams far = p;
  vision::Pose gone;
  gone.x = -20;
  const GestaltOutput third = gestaltStep(far, after, {}, gone, {5, 0});
  EXPECT_EQ(totalPoints(third.map), 0.0);
  EXPECT_EQ(third.work.cells_scrolled_in, 2500u);
}

TEST(GestaltMap, CellsIdleForMaxIdlesCyclesAreZeroed) {
  GestaltParams p = centredParams();
  p.max_idles = 3;
  const std::vector<Eigen::Vector3f> a = {{1.0f, 0.0f, 0.1f}};
  const std::vector<Eigen::Vector3f> b = {{2.0f, 0.0f, 0.1f}};
  MapState m = gestaltStep(p, initMap(p, {}), a, {}, {5, 0}).map;
  const std::size_t ca = test::cellAt(m, 1.0, 0.0);
  const std::size_t cb = test::cellAt(m, 2.0, 0.0);
  // Cycle 2 and 3: a gets nothing, b gets a point each time.
  for (std::uint32_t k = 1; k <= 2; ++k) {
    const GestaltOutput out = gestaltStep(p, m, b, {}, {5, 0});
    m = out.map;
    EXPECT_EQ(m.idle[ca], k);
    EXPECT_EQ(m.moments[ca].n, 1);
    EXPECT_EQ(m.idle[cb], 0u);
    EXPECT_EQ(out.work.cells_idled_out, 0u);
  }
  // Cycle 4: the third idle cycle in a row zeroes a; b is fed again.
  const GestaltOutput out = gestaltStep(p, m, b, {}, {5, 0});
  EXPECT_EQ(out.work.cells_idled_out, 1u);
  EXPECT_EQ(out.map.moments[ca], CellMoments{});
  EXPECT_EQ(out.map.idle[ca], 0u);
  EXPECT_EQ(out.map.moments[cb].n, 3);
  EXPECT_EQ(out.map.cycle, 4u);
  // A fresh point resets the count.
  MapState r = gestaltStep(p, out.map, a, {}, {5, 0}).map;
  r = gestaltStep(p, r, {}, {}, {5, 0}).map;
  r = gestaltStep(p, r, a, {}, {5, 0}).map;
  EXPECT_EQ(r.idle[ca], 0u);
  EXPECT_EQ(r.moments[ca].n, 2);
}

TEST(GestaltMap, DataBeyondGridDistTimeoutIsThrownOut) {
  GestaltParams p = centredParams();
  p.grid_dist_timeout = 2.0;
  // One point 1.5 m ahead, one 3.5 m ahead (beyond the time-out radius).
  const std::vector<Eigen::Vector3f> pts = {{1.5f, 0, 0}, {3.5f, 0, 0}};
  const GestaltOutput first = gestaltStep(p, initMap(p, {}), pts, {}, {5, 0});
  // New data beyond the radius is used this cycle …
  EXPECT_EQ(totalPoints(first.map), 2.0);
  EXPECT_EQ(first.work.cells_timed_out, 0u);
  // … and thrown out at the start of the next.
  const GestaltOutput second = gestaltStep(p, first.map, {}, {}, {5, 0});
  EXPECT_EQ(second.work.cells_timed_out, 1u);
  EXPECT_EQ(totalPoints(second.map), 1.0);
  EXPECT_EQ(second.map.moments[test::cellAt(second.map, 1.5, 0)].n, 1);
  // Backing away 1 m puts the remaining point 2.5 m from the rover.
  vision::Pose back;
  back.x = -1.0;
  const GestaltOutput third = gestaltStep(p, second.map, {}, back, {5, 0});
  EXPECT_EQ(third.work.cells_timed_out, 1u);
  EXPECT_EQ(totalPoints(third.map), 0.0);
}

TEST(GestaltMap, CanonicalBytesFollowTheContent) {
  const GestaltParams p = centredParams();
  MapState a = initMap(p, {});
  const MapState b = a;
  EXPECT_EQ(canonicalBytes(a), canonicalBytes(b));
  a.moments[7].add(0.01, 0.02, 0.03);
  EXPECT_NE(canonicalBytes(a), canonicalBytes(b));
  MapState c = b;
  c.idle[3] = 1;
  EXPECT_NE(canonicalBytes(c), canonicalBytes(b));
  EXPECT_GE(canonicalBytes(b).size(), b.cellCount() * (sizeof(CellMoments) + 7));
}

}  // namespace
}  // namespace ftsim::nav
